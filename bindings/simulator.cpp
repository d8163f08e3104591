// Python bindings of include/vlcloc/simulator.hpp: the rolling-shutter renderer and the dataset writer.
#include "bind.hpp"

#include <pybind11/functional.h>

#include <vlcloc/dataset.hpp>
#include <vlcloc/decoder.hpp>
#include <vlcloc/localizer.hpp>
#include <vlcloc/replay.hpp>
#include <vlcloc/simulator.hpp>

#include <cstring>
#include <functional>
#include <memory>
#include <sstream>

namespace vlcloc::python {

void bind_simulator(py::module_& m) {
  // ---- Simulator ------------------------------------------------------------------------
  py::class_<Distractor> dis(m, "Distractor", "A light source not in the LED map (what a decoder must reject).");
  py::enum_<Distractor::Kind>(dis, "Kind")
      .value("UNMODULATED_LAMP", Distractor::Kind::kUnmodulatedLamp)
      .value("WINDOW", Distractor::Kind::kWindow)
      .value("REFLECTION", Distractor::Kind::kReflection);
  def_kwargs_init<Distractor>(dis);
  dis.def_readwrite("kind", &Distractor::kind)
      .def_readwrite("position_m", &Distractor::position_m)
      .def_readwrite("radius_m", &Distractor::radius_m)
      .def_readwrite("size_m", &Distractor::size_m)
      .def_readwrite("yaw_rad", &Distractor::yaw_rad)
      .def_readwrite("brightness", &Distractor::brightness)
      .def_readwrite("source_lamp", &Distractor::source_lamp)
      .def_readwrite("blur_sigma_px", &Distractor::blur_sigma_px);

  // Real optics (lamp_optics.hpp; docs/simulator.md "Real optics"): all off by default.
  auto lrad = py::class_<LampRadiance>(
      m, "LampRadiance",
      "Radiance across a lamp's face: base(rho) (1 + unevenness cos theta) + centre_gain exp(-rho^2 / 2 "
      "centre_width^2) "
      "+ ring_gain exp(-(rho - ring_radius)^2 / 2 ring_width^2), base = 1 - (1 - edge_level) rho^2; rho in lamp radii. "
      "The defaults are a uniform disk.");
  def_kwargs_init<LampRadiance>(lrad);
  lrad.def_readwrite("centre_gain", &LampRadiance::centre_gain, "A bright centre, >= 0.")
      .def_readwrite("centre_width", &LampRadiance::centre_width, "Lamp radii, > 0.")
      .def_readwrite("ring_gain", &LampRadiance::ring_gain, "A reflector's bright ring, >= 0.")
      .def_readwrite("ring_radius", &LampRadiance::ring_radius, "Lamp radii, (0, 1].")
      .def_readwrite("ring_width", &LampRadiance::ring_width, "Lamp radii, > 0.")
      .def_readwrite("edge_level", &LampRadiance::edge_level, "Base level at the rim relative to the centre, [0, 1].")
      .def_readwrite("unevenness", &LampRadiance::unevenness, "Amplitude of the angular variation, [0, 1).")
      .def("is_uniform", &LampRadiance::is_uniform, "True for the uniform disk (the default).");
  m.def("lamp_radiance", &lamp_radiance, py::arg("radiance"), py::arg("rho"), py::arg("theta_rad"),
        "Relative radiance L(rho, theta) of the pattern (theta relative to the lamp's own angle).");
  auto glare = py::class_<GlarePsf>(
      m, "GlarePsf",
      "Glare halo applied to every source before the readout (so the stripes cross it): (1 - halo_fraction) G + "
      "halo_fraction (M * G), M the Moffat profile (1 + r^2 / halo_width_px^2)^-halo_beta, truncated at 1/1000 of "
      "its peak and normalised.");
  def_kwargs_init<GlarePsf>(glare);
  glare.def_readwrite("halo_fraction", &GlarePsf::halo_fraction, "Share of the light in the halo, [0, 1); 0 = none.")
      .def_readwrite("halo_width_px", &GlarePsf::halo_width_px, "Moffat alpha, pixels, (0, 200].")
      .def_readwrite("halo_beta", &GlarePsf::halo_beta, "Moffat tail exponent, (1, 10].")
      .def("enabled", &GlarePsf::enabled, "True when halo_fraction > 0.");
  m.def("glare_halo_radius_px", &glare_halo_radius_px, py::arg("glare"),
        "Radius of the truncated halo kernel, pixels (0 when the halo is off).");
  m.def("glare_halo_profile", &glare_halo_profile, py::arg("glare"), py::arg("r_px"),
        "The normalised, truncated halo profile at distance r_px (sums to 1 over the pixel grid).");
  auto resp = py::class_<CameraResponse>(
      m, "CameraResponse",
      "Camera output beyond the raw sensor: vignetting (1 + a q^2)^-2 with 1 - vignetting_loss at the farthest "
      "corner, per-channel colours of lamps and ambient (3 channels), tone curve v^(1/gamma).");
  def_kwargs_init<CameraResponse>(resp);
  resp.def_readwrite("vignetting_loss", &CameraResponse::vignetting_loss,
                     "Illumination lost at the farthest corner, [0, 1).")
      .def_readwrite("gamma", &CameraResponse::gamma, "Tone curve exponent, [1, 4]; 1 = linear.")
      .def_readwrite("lamp_colour_bgr", &CameraResponse::lamp_colour_bgr,
                     "Per-channel gains (B, G, R) of the lamps' light.")
      .def_readwrite("ambient_colour_bgr", &CameraResponse::ambient_colour_bgr,
                     "Per-channel gains (B, G, R) of the ambient.")
      .def("is_identity", &CameraResponse::is_identity, "True for the raw sensor output (the default).");
  m.def("vignetting_factor", &vignetting_factor, py::arg("response"), py::arg("q"),
        "V at normalised distance q (1 = the farthest image corner) from the principal point.");

  auto rop = py::class_<RenderOptions>(m, "RenderOptions", "How render_frame draws a frame (docs/simulator.md).");
  def_kwargs_init<RenderOptions>(rop);
  rop.def_readwrite("bit_depth", &RenderOptions::bit_depth, "8 or 16.")
      .def_readwrite("channels", &RenderOptions::channels, "1 (grey) or 3 (BGR).")
      .def_readwrite("supersample", &RenderOptions::supersample)
      .def_readwrite("exposure_s", &RenderOptions::exposure_s)
      .def_readwrite("lamp_brightness", &RenderOptions::lamp_brightness)
      .def_readwrite("ambient", &RenderOptions::ambient)
      .def_readwrite("blur_sigma_px", &RenderOptions::blur_sigma_px)
      .def_readwrite("isp_blur_sigma_px", &RenderOptions::isp_blur_sigma_px)
      .def_readwrite("read_noise", &RenderOptions::read_noise)
      .def_readwrite("full_well_electrons", &RenderOptions::full_well_electrons)
      .def_readwrite("gain", &RenderOptions::gain)
      .def_readwrite("phase_seed", &RenderOptions::phase_seed)
      .def_readwrite("distractors", &RenderOptions::distractors, "List of Distractor (a copy; assign to replace).")
      .def_readwrite("radiance", &RenderOptions::radiance,
                     "LampRadiance of each map lamp's face (a copy; assign to replace).")
      .def_readwrite("glare", &RenderOptions::glare, "GlarePsf around every source (a copy; assign to replace).")
      .def_readwrite("response", &RenderOptions::response, "CameraResponse (a copy; assign to replace).");

  py::class_<LampTruth>(m, "LampTruth", "Ground truth of one map lamp in one rendered frame.")
      .def_readonly("map_index", &LampTruth::map_index)
      .def_readonly("id", &LampTruth::id)
      .def_readonly("in_front", &LampTruth::in_front)
      .def_readonly("visible", &LampTruth::visible)
      .def_readonly("on_border", &LampTruth::on_border)
      .def_readonly("ellipse", &LampTruth::ellipse, "The lamp's image ellipse, distorted pixels.")
      .def_readonly("conic_undistorted", &LampTruth::conic_undistorted, "Exact conic in ideal pixels.")
      .def_readonly("center_px", &LampTruth::center_px, "Image of the disk centre, distorted pixels.")
      .def_readonly("stripe_period_lines", &LampTruth::stripe_period_lines)
      .def_readonly("phase", &LampTruth::phase)
      .def_readonly("frequency_hz", &LampTruth::frequency_hz)
      .def_readonly("duty_cycle", &LampTruth::duty_cycle)
      .def_readonly("lit_first_line", &LampTruth::lit_first_line,
                    "First in-frame line on which the lamp's full-on light lifts a stored value by >= 0.1 of full "
                    "scale above the ambient (halo included); -1 when none.")
      .def_readonly("lit_last_line", &LampTruth::lit_last_line, "Last such line; -1 when none.")
      .def_readonly("radiance_angle_rad", &LampTruth::radiance_angle_rad, "Direction of the lamp's unevenness.")
      .def("__repr__", [](const LampTruth& t) {
        std::ostringstream os;
        os << "LampTruth(id='" << t.id << "', visible=" << (t.visible ? "True" : "False")
           << ", center_px=" << fmt_vec(t.center_px) << ", a=" << t.ellipse.semi_major_px << ")";
        return os.str();
      });

  py::class_<RenderedFrame>(m, "RenderedFrame", "A rendered frame and the truth of every map lamp in it.")
      .def_property_readonly(
          "image", [](py::object self) { return image_view_numpy(self.cast<const RenderedFrame&>().image, self); },
          "The image as numpy (H x W or H x W x 3, uint8/uint16), a view that keeps this frame alive.")
      .def_property_readonly(
          "lamps", [](py::object self) { return ref_list(self.cast<const RenderedFrame&>().lamps, self); },
          "One LampTruth per map lamp, in map order.")
      .def("__repr__", [](const RenderedFrame& f) {
        int vis = 0;
        for (const auto& l : f.lamps) vis += l.visible;
        std::ostringstream os;
        os << "RenderedFrame(" << f.image.width << "x" << f.image.height << "x" << f.image.channels << ", "
           << (f.image.depth == PixelDepth::k8U ? "uint8" : "uint16") << ", " << vis << " lamps visible)";
        return os.str();
      });

  m.def("pwm_on_fraction", &pwm_on_fraction, py::arg("c0"), py::arg("width_cycles"), py::arg("duty"),
        "Fraction of the window [c0, c0 + width] (PWM cycles) during which the square wave is on.");
  m.def("render_frame", &render_frame, py::arg("camera"), py::arg("leds"), py::arg("map_from_cam"),
        py::arg("frame_time_s") = 0.0, py::arg("options") = RenderOptions{}, py::arg("seed") = 0,
        py::call_guard<py::gil_scoped_release>(),
        "Renders one rolling-shutter frame with exact ground truth. Deterministic by seed; releases the GIL. "
        "Raises ValueError for an invalid camera, map or options.");

  auto an = py::class_<AttitudeNoise>(m, "AttitudeNoise", "Errors of the simulated angle sensor.");
  def_kwargs_init<AttitudeNoise>(an);
  an.def_readwrite("gravity_sigma_rad", &AttitudeNoise::gravity_sigma_rad)
      .def_readwrite("yaw_sigma_rad", &AttitudeNoise::yaw_sigma_rad)
      .def_readwrite("correlation_time_s", &AttitudeNoise::correlation_time_s)
      .def_readwrite("white_fraction", &AttitudeNoise::white_fraction);

  py::class_<Trajectory> tr(m, "Trajectory", "The simulated camera's path (static poses or a walk).");
  py::enum_<Trajectory::Kind>(tr, "Kind")
      .value("STATIC", Trajectory::Kind::kStatic)
      .value("WALK", Trajectory::Kind::kWalk);
  def_kwargs_init<Trajectory>(tr);
  tr.def_readwrite("kind", &Trajectory::kind)
      .def_readwrite("poses", &Trajectory::poses, "List of Pose (a copy; assign to replace).")
      .def_readwrite("frames_per_pose", &Trajectory::frames_per_pose)
      .def_property(
          "waypoints", [](const Trajectory& t) { return rows3(t.waypoints); },
          [](Trajectory& t, const py::object& p) { t.waypoints = numpy_to_points3(p); }, "N x 3 walk polyline.")
      .def_readwrite("speed_mps", &Trajectory::speed_mps)
      .def_readwrite("max_tilt_rad", &Trajectory::max_tilt_rad)
      .def_readwrite("sway_period_s", &Trajectory::sway_period_s);

  auto sc = py::class_<SimulationScene>(m, "SimulationScene", "A scene vlcloc_simulate runs (docs/simulator.md).");
  def_kwargs_init<SimulationScene>(sc);
  sc.def_readwrite("name", &SimulationScene::name)
      .def_readwrite("camera", &SimulationScene::camera)
      .def_readwrite("leds", &SimulationScene::leds)
      .def_readwrite("render", &SimulationScene::render)
      .def_readwrite("trajectory", &SimulationScene::trajectory)
      .def_readwrite("frame_rate_hz", &SimulationScene::frame_rate_hz)
      .def_readwrite("frames", &SimulationScene::frames, "0: the default count.")
      .def_readwrite("start_time_s", &SimulationScene::start_time_s)
      .def_readwrite("write_imu", &SimulationScene::write_imu)
      .def_readwrite("imu_rate_hz", &SimulationScene::imu_rate_hz)
      .def_readwrite("attitude_noise", &SimulationScene::attitude_noise)
      .def_property(
          "image_format",
          [](const SimulationScene& s) {
            return s.image_format == SimulationScene::ImageFormat::kJpeg ? "jpeg" : "png";
          },
          [](SimulationScene& s, const std::string& f) {
            if (f == "png")
              s.image_format = SimulationScene::ImageFormat::kPng;
            else if (f == "jpeg")
              s.image_format = SimulationScene::ImageFormat::kJpeg;
            else
              throw py::value_error("image_format must be 'png' or 'jpeg'");
          },
          "'png' (default) or 'jpeg' frame files.")
      .def_readwrite("jpeg_quality", &SimulationScene::jpeg_quality, "JPEG quality, [1, 100].")
      .def("__repr__", [](const SimulationScene& s) {
        return "SimulationScene(name='" + s.name + "', " + std::to_string(s.leds.lamps.size()) + " lamps, " +
               std::to_string(scene_frame_count(s)) + " frames)";
      });
  m.def("trajectory_pose", &trajectory_pose, py::arg("trajectory"), py::arg("frame_rate_hz"), py::arg("t_s"),
        "Pose of the camera at t_s seconds since the first frame.");
  m.def("scene_frame_count", &scene_frame_count, py::arg("scene"), "Number of frames the scene renders.");
  m.def("simulation_preset_names", &simulation_preset_names, "Names of the built-in scenes.");
  m.def("simulation_preset", &simulation_preset, py::arg("name"), "A built-in scene (ValueError for an unknown name).");
  m.def("simulation_preset_description", &simulation_preset_description, py::arg("name"),
        "One line saying what the preset renders (ValueError for an unknown name).");
  m.def("load_simulation_scene", &load_simulation_scene, py::arg("path"),
        "Reads a scene YAML file (DatasetError names file, line and field).");
  py::class_<SimulationSummary>(m, "SimulationSummary", "What simulate_dataset wrote.")
      .def_readonly("frames", &SimulationSummary::frames)
      .def_readonly("imu_samples", &SimulationSummary::imu_samples)
      .def_readonly("mean_lamps_visible", &SimulationSummary::mean_lamps_visible)
      .def_readonly("frames_without_lamp", &SimulationSummary::frames_without_lamp)
      .def("__repr__", [](const SimulationSummary& s) {
        std::ostringstream os;
        os << "SimulationSummary(frames=" << s.frames << ", imu_samples=" << s.imu_samples
           << ", mean_lamps_visible=" << s.mean_lamps_visible << ", frames_without_lamp=" << s.frames_without_lamp
           << ")";
        return os.str();
      });
  m.def(
      "simulate_dataset",
      [](const SimulationScene& scene, const std::string& out_dir, std::uint64_t seed, int frames_override,
         const py::object& progress) {
        auto cb = threadsafe_callback<int, int>(progress);
        py::gil_scoped_release release;
        return simulate_dataset(scene, out_dir, seed, frames_override, cb);
      },
      py::arg("scene"), py::arg("out_dir"), py::arg("seed") = 0, py::arg("frames_override") = 0,
      py::arg("progress") = py::none(),
      "Writes a dataset folder (+ truth.csv). progress(done, total) is called after each frame. Releases the GIL.");
}

}  // namespace vlcloc::python
