// The simulator's scene files (docs/simulator.md, "Scene files"): YAML read with the
// one reader of src/yaml_file.hpp, so every mistake names its file, line and field.
#include <vlcloc/dataset.hpp>
#include <vlcloc/simulator.hpp>

#include "simulation_scenes.hpp"
#include "yaml_file.hpp"

#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace vlcloc {
namespace fs = std::filesystem;
using detail::YamlFile;

namespace {

void parse_camera(const YamlFile& y, const YAML::Node& n, Camera& cam) {
  const std::string p = "camera.";
  if (n["image_width"]) cam.width = y.integer(n["image_width"], p + "image_width");
  if (n["image_height"]) cam.height = y.integer(n["image_height"], p + "image_height");
  if (n["camera_matrix"]) {
    const YAML::Node m = n["camera_matrix"];
    if (!m.IsSequence() || m.size() != 9) y.fail(m, p + "camera_matrix", "must be 9 numbers, row-major");
    for (int i = 0; i < 9; ++i) cam.K(i / 3, i % 3) = y.finite_number(m[i], p + "camera_matrix");
  }
  for (const char* k : {"fx", "fy", "cx", "cy"})
    if (n[k]) {
      const double v = y.finite_or(n, k, p, 0.0);
      const std::string key = k;
      if (key == "fx") cam.K(0, 0) = v;
      if (key == "fy") cam.K(1, 1) = v;
      if (key == "cx") cam.K(0, 2) = v;
      if (key == "cy") cam.K(1, 2) = v;
    }
  if (n["distortion_coefficients"]) {
    const YAML::Node d = n["distortion_coefficients"];
    if (!d.IsSequence() || (d.size() != 0 && d.size() != 4 && d.size() != 5 && d.size() != 8))
      y.fail(d, p + "distortion_coefficients", "must be 0, 4, 5 or 8 numbers");
    cam.distortion.setZero();
    for (std::size_t i = 0; i < d.size(); ++i)
      cam.distortion[static_cast<int>(i)] = y.finite_number(d[i], p + "distortion_coefficients");
  }
  cam.line_time_s = y.finite_or(n, "line_time_s", p, cam.line_time_s);
  cam.exposure_s = y.finite_or(n, "exposure_s", p, cam.exposure_s);
  if (n["readout"]) {
    const auto r = y.scalar(n["readout"], p + "readout");
    if (r == "rows")
      cam.readout = Readout::kRows;
    else if (r == "columns")
      cam.readout = Readout::kColumns;
    else
      y.fail(n["readout"], p + "readout", "must be rows or columns, found '" + r + "'");
  }
  if (const auto e = validate(cam)) y.fail(n, "camera", std::string(*e));
}

Lamp parse_lamp(const YamlFile& y, const YAML::Node& n, const std::string& p) {
  Lamp l;
  if (!n["id"]) y.fail(n, p + "id", "missing");
  l.id = y.scalar(n["id"], p + "id");
  if (!n["position"]) y.fail(n, p + "position", "missing");
  l.position_m = y.vector<3>(n["position"], p + "position");
  l.radius_m = y.required_finite(n, "radius", p);
  l.frequency_hz = y.required_finite(n, "frequency_hz", p);
  l.duty_cycle = y.required_finite(n, "duty_cycle", p);
  if (const auto e = validate(l)) y.fail(n, p.substr(0, p.size() - 1), *e);
  return l;
}

Distractor parse_distractor(const YamlFile& y, const YAML::Node& n, const std::string& p, const LedMap& leds) {
  Distractor d;
  const std::string kind = n["kind"] ? y.scalar(n["kind"], p + "kind") : "";
  if (kind == "window")
    d.kind = Distractor::Kind::kWindow;
  else if (kind == "unmodulated_lamp")
    d.kind = Distractor::Kind::kUnmodulatedLamp;
  else if (kind == "reflection")
    d.kind = Distractor::Kind::kReflection;
  else
    y.fail(n, p + "kind", "must be window, unmodulated_lamp or reflection, found '" + kind + "'");
  if (!n["position"]) y.fail(n, p + "position", "missing");
  d.position_m = y.vector<3>(n["position"], p + "position");
  d.radius_m = y.finite_or(n, "radius_m", p, d.radius_m);
  if (n["size_m"]) d.size_m = y.vector<2>(n["size_m"], p + "size_m");
  d.yaw_rad = deg_to_rad(y.finite_or(n, "yaw_deg", p, 0.0));
  d.brightness = y.finite_or(n, "brightness", p, d.brightness);
  d.blur_sigma_px = y.finite_or(n, "blur_sigma_px", p, d.blur_sigma_px);
  if (d.kind == Distractor::Kind::kReflection) {
    if (!n["source_lamp"]) y.fail(n, p + "source_lamp", "missing (the id of the reflected lamp)");
    const auto id = y.scalar(n["source_lamp"], p + "source_lamp");
    const auto i = leds.index_of(id);
    if (!i) y.fail(n["source_lamp"], p + "source_lamp", "no lamp '" + id + "' in the map");
    d.source_lamp = *i;
  }
  if (!(d.radius_m > 0.0) || !(d.size_m.minCoeff() > 0.0) || !(d.brightness >= 0.0) || !(d.blur_sigma_px >= 0.0))
    y.fail(n, p.substr(0, p.size() - 1), "radius_m and size_m must be > 0, brightness and blur_sigma_px >= 0");
  return d;
}

// render.radiance, render.glare, render.response (lamp_optics.hpp): each key
// optional, ranges as render_frame checks them.
void parse_optics(const YamlFile& y, const YAML::Node& r, RenderOptions& o) {
  const auto range = [&](const YAML::Node& n, const std::string& field, double v, double lo, double hi, bool lo_open,
                         bool hi_open) {
    if ((lo_open ? !(v > lo) : !(v >= lo)) || (hi_open ? !(v < hi) : !(v <= hi)))
      y.fail(n, field,
             std::string("must be in ") + (lo_open ? "(" : "[") + std::to_string(lo) + ", " + std::to_string(hi) +
                 (hi_open ? ")" : "]"));
    return v;
  };
  const auto num = [&](const YAML::Node& m, const std::string& path, const char* key, double& v, double lo, double hi,
                       bool lo_open, bool hi_open) {
    if (!m[key]) return;
    v = range(m[key], path + key, y.finite_or(m, key, path, v), lo, hi, lo_open, hi_open);
  };
  constexpr double kBig = 1e9;
  if (const YAML::Node m = r["radiance"]) {
    if (!m.IsMap()) y.fail(m, "render.radiance", "must be a map");
    const std::string p = "render.radiance.";
    LampRadiance& a = o.radiance;
    num(m, p, "centre_gain", a.centre_gain, 0.0, kBig, false, false);
    num(m, p, "centre_width", a.centre_width, 0.0, kBig, true, false);
    num(m, p, "ring_gain", a.ring_gain, 0.0, kBig, false, false);
    num(m, p, "ring_radius", a.ring_radius, 0.0, 1.0, true, false);
    num(m, p, "ring_width", a.ring_width, 0.0, kBig, true, false);
    num(m, p, "edge_level", a.edge_level, 0.0, 1.0, false, false);
    num(m, p, "unevenness", a.unevenness, 0.0, 1.0, false, true);
  }
  if (const YAML::Node m = r["glare"]) {
    if (!m.IsMap()) y.fail(m, "render.glare", "must be a map");
    const std::string p = "render.glare.";
    num(m, p, "halo_fraction", o.glare.halo_fraction, 0.0, 1.0, false, true);
    num(m, p, "halo_width_px", o.glare.halo_width_px, 0.0, 200.0, true, false);
    num(m, p, "halo_beta", o.glare.halo_beta, 1.0, 10.0, true, false);
  }
  if (const YAML::Node m = r["response"]) {
    if (!m.IsMap()) y.fail(m, "render.response", "must be a map");
    const std::string p = "render.response.";
    CameraResponse& c = o.response;
    num(m, p, "vignetting_loss", c.vignetting_loss, 0.0, 1.0, false, true);
    num(m, p, "gamma", c.gamma, 1.0, 4.0, false, false);
    for (const char* k : {"lamp_colour_bgr", "ambient_colour_bgr"})
      if (m[k]) {
        const Eigen::Vector3d v = y.vector<3>(m[k], p + k);
        if (!(v.minCoeff() >= 0.0)) y.fail(m[k], p + k, "must be >= 0");
        (std::string(k) == "lamp_colour_bgr" ? c.lamp_colour_bgr : c.ambient_colour_bgr) = v;
      }
  }
}

// Lamps: a leds.yaml, a generated grid, or an inline list.
void parse_lamps(const YamlFile& y, const YAML::Node& root, const fs::path& dir, SimulationScene& s) {
  if (root["leds_file"]) s.leds = load_led_map((dir / y.scalar(root["leds_file"], "leds_file")).string());
  if (const YAML::Node g = root["lamp_grid"]) {
    const std::string p = "lamp_grid.";
    const int rows = g["rows"] ? y.integer(g["rows"], p + "rows") : 3;
    const int cols = g["cols"] ? y.integer(g["cols"], p + "cols") : 4;
    if (rows < 1 || cols < 1 || rows * cols > 400) y.fail(g, p + "rows", "rows, cols must be >= 1, rows * cols <= 400");
    const double ratio = y.finite_or(g, "frequency_ratio", p, 1.09);
    if (!(ratio > 1.0)) y.fail(g, p + "frequency_ratio", "must be > 1");
    s.leds = detail::lamp_grid(rows, cols, y.finite_or(g, "spacing_m", p, 1.2), y.finite_or(g, "z_m", p, 3.0),
                               y.finite_or(g, "radius_m", p, 0.075), y.finite_or(g, "min_frequency_hz", p, 1500.0),
                               ratio, deg_to_rad(y.finite_or(g, "map_north_deg", p, 0.0)));
  }
  if (const YAML::Node l = root["leds"]) {
    if (!l.IsSequence() || l.size() == 0) y.fail(l, "leds", "must be a non-empty sequence");
    s.leds.lamps.clear();
    for (std::size_t i = 0; i < l.size(); ++i)
      s.leds.lamps.push_back(parse_lamp(y, l[i], "leds[" + std::to_string(i) + "]."));
  }
  if (root["map_north_deg"]) s.leds.map_north_rad = deg_to_rad(y.finite_or(root, "map_north_deg", "", 0.0));
  if (const auto e = validate(s.leds)) y.fail(root["leds"] ? root["leds"] : root, "leds", *e);
}

// trajectory: held poses (static) or a walk along waypoints, with its motion.
void parse_trajectory(const YamlFile& y, const YAML::Node& t, SimulationScene& s) {
  const std::string p = "trajectory.";
  const std::string type = t["type"] ? y.scalar(t["type"], p + "type") : "";
  if (type == "static") {
    s.trajectory = Trajectory{};
    s.trajectory.kind = Trajectory::Kind::kStatic;
    const YAML::Node poses = t["poses"];
    if (!poses || !poses.IsSequence() || poses.size() == 0) y.fail(t, p + "poses", "must be a non-empty sequence");
    for (std::size_t i = 0; i < poses.size(); ++i) {
      const YAML::Node q = poses[i];
      const std::string pp = p + "poses[" + std::to_string(i) + "].";
      if (!q["position"]) y.fail(q, pp + "position", "missing");
      const Eigen::Vector3d pos = y.vector<3>(q["position"], pp + "position");
      if (q["q_wxyz"]) {
        const Eigen::Vector4d w = y.vector<4>(q["q_wxyz"], pp + "q_wxyz");
        if (std::abs(w.norm() - 1.0) > 1e-3) y.fail(q["q_wxyz"], pp + "q_wxyz", "must be a unit quaternion");
        s.trajectory.poses.push_back(Pose::from_quaternion(Eigen::Quaterniond(w[0], w[1], w[2], w[3]), pos));
      } else {
        s.trajectory.poses.push_back(detail::upward_pose(pos, y.finite_or(q, "yaw_deg", pp, 0.0),
                                                         y.finite_or(q, "tilt_deg", pp, 0.0),
                                                         y.finite_or(q, "tilt_axis_deg", pp, 0.0)));
      }
    }
    s.trajectory.frames_per_pose = t["frames_per_pose"] ? y.integer(t["frames_per_pose"], p + "frames_per_pose") : 1;
    if (s.trajectory.frames_per_pose < 1) y.fail(t["frames_per_pose"], p + "frames_per_pose", "must be >= 1");
    s.frame_rate_hz = 2.0;
    s.frames = 0;
  } else if (type == "walk") {
    s.trajectory.kind = Trajectory::Kind::kWalk;
    const YAML::Node w = t["waypoints"];
    if (!w || !w.IsSequence() || w.size() < 2) y.fail(t, p + "waypoints", "must be a sequence of >= 2 [x, y, z]");
    s.trajectory.waypoints.clear();
    for (std::size_t i = 0; i < w.size(); ++i)
      s.trajectory.waypoints.push_back(y.vector<3>(w[i], p + "waypoints[" + std::to_string(i) + "]"));
    s.trajectory.speed_mps = y.finite_or(t, "speed_mps", p, s.trajectory.speed_mps);
    s.trajectory.max_tilt_rad = deg_to_rad(y.finite_or(t, "max_tilt_deg", p, rad_to_deg(s.trajectory.max_tilt_rad)));
    s.trajectory.sway_period_s = y.finite_or(t, "sway_period_s", p, s.trajectory.sway_period_s);
    if (!(s.trajectory.speed_mps > 0.0)) y.fail(t, p + "speed_mps", "must be > 0");
    if (!(s.trajectory.sway_period_s > 0.0)) y.fail(t, p + "sway_period_s", "must be > 0");
    auto& tr = s.trajectory;
    tr.turn_rate_rad_s = deg_to_rad(y.finite_or(t, "turn_rate_deg_s", p, rad_to_deg(tr.turn_rate_rad_s)));
    tr.turn_period_s = y.finite_or(t, "turn_period_s", p, tr.turn_period_s);
    tr.shake_rad = deg_to_rad(y.finite_or(t, "shake_deg", p, rad_to_deg(tr.shake_rad)));
    tr.shake_frequency_hz = y.finite_or(t, "shake_frequency_hz", p, tr.shake_frequency_hz);
    tr.vibration_rad = deg_to_rad(y.finite_or(t, "vibration_deg", p, rad_to_deg(tr.vibration_rad)));
    tr.vibration_m = y.finite_or(t, "vibration_m", p, tr.vibration_m);
    tr.vibration_frequency_hz = y.finite_or(t, "vibration_frequency_hz", p, tr.vibration_frequency_hz);
    if (!(tr.turn_period_s > 0.0)) y.fail(t, p + "turn_period_s", "must be > 0");
    if (!(tr.shake_frequency_hz > 0.0)) y.fail(t, p + "shake_frequency_hz", "must be > 0");
    if (!(tr.vibration_frequency_hz > 0.0)) y.fail(t, p + "vibration_frequency_hz", "must be > 0");
  } else {
    y.fail(t, p + "type", "must be static or walk, found '" + type + "'");
  }
  s.frame_rate_hz = y.finite_or(t, "frame_rate_hz", p, s.frame_rate_hz);
  if (t["frames"]) s.frames = y.integer(t["frames"], p + "frames");
  if (t["motion_during_readout"])
    s.motion_during_readout = y.boolean(t["motion_during_readout"], p + "motion_during_readout");
  if (!(s.frame_rate_hz > 0.0) || s.frame_rate_hz > 1000.0) y.fail(t, p + "frame_rate_hz", "must be in (0, 1000]");
  if (s.frames < 0) y.fail(t["frames"], p + "frames", "must be >= 0");
}

// imu: the angle sensor's rate and error model.
void parse_imu(const YamlFile& y, const YAML::Node& im, SimulationScene& s) {
  const std::string p = "imu.";
  if (im["enabled"]) s.write_imu = y.boolean(im["enabled"], p + "enabled");
  s.imu_rate_hz = y.finite_or(im, "rate_hz", p, s.imu_rate_hz);
  auto& a = s.attitude_noise;
  a.gravity_sigma_rad = deg_to_rad(y.finite_or(im, "gravity_sigma_deg", p, rad_to_deg(a.gravity_sigma_rad)));
  a.yaw_sigma_rad = deg_to_rad(y.finite_or(im, "yaw_sigma_deg", p, rad_to_deg(a.yaw_sigma_rad)));
  a.correlation_time_s = y.finite_or(im, "correlation_time_s", p, a.correlation_time_s);
  a.white_fraction = y.finite_or(im, "white_fraction", p, a.white_fraction);
  a.bias_step_s = y.finite_or(im, "bias_step_s", p, a.bias_step_s);
  if (!(a.bias_step_s >= 0.0)) y.fail(im["bias_step_s"], p + "bias_step_s", "must be >= 0");
  if (!(s.imu_rate_hz > 0.0) || s.imu_rate_hz > 10000.0) y.fail(im, p + "rate_hz", "must be in (0, 10000]");
  if (!(a.gravity_sigma_rad >= 0.0) || !(a.yaw_sigma_rad >= 0.0))
    y.fail(im, p + "gravity_sigma_deg", "sigmas must be >= 0");
  if (!(a.correlation_time_s > 0.0)) y.fail(im, p + "correlation_time_s", "must be > 0");
  if (!(a.white_fraction >= 0.0 && a.white_fraction <= 1.0)) y.fail(im, p + "white_fraction", "must be in [0, 1]");
}

// render: the sensor and the optics (ranges as render_frame checks them).
void parse_render(const YamlFile& y, const YAML::Node& r, RenderOptions& o) {
  const std::string p = "render.";
  if (r["bit_depth"]) o.bit_depth = y.integer(r["bit_depth"], p + "bit_depth");
  if (r["channels"]) o.channels = y.integer(r["channels"], p + "channels");
  if (r["supersample"]) o.supersample = y.integer(r["supersample"], p + "supersample");
  if (r["phase_seed"]) o.phase_seed = y.unsigned64(r["phase_seed"], p + "phase_seed");
  o.exposure_s = y.finite_or(r, "exposure_s", p, o.exposure_s);
  o.lamp_brightness = y.finite_or(r, "lamp_brightness", p, o.lamp_brightness);
  o.ambient = y.finite_or(r, "ambient", p, o.ambient);
  o.blur_sigma_px = y.finite_or(r, "blur_sigma_px", p, o.blur_sigma_px);
  o.isp_blur_sigma_px = y.finite_or(r, "isp_blur_sigma_px", p, o.isp_blur_sigma_px);
  o.read_noise = y.finite_or(r, "read_noise", p, o.read_noise);
  o.full_well_electrons = y.finite_or(r, "full_well_electrons", p, o.full_well_electrons);
  o.gain = y.finite_or(r, "gain", p, o.gain);
  if (o.bit_depth != 8 && o.bit_depth != 16) y.fail(r["bit_depth"], p + "bit_depth", "must be 8 or 16");
  if (o.channels != 1 && o.channels != 3) y.fail(r["channels"], p + "channels", "must be 1 or 3");
  if (o.supersample < 1 || o.supersample > 32) y.fail(r["supersample"], p + "supersample", "must be in [1, 32]");
  for (const char* k : {"exposure_s", "lamp_brightness", "ambient", "blur_sigma_px", "isp_blur_sigma_px", "read_noise",
                        "full_well_electrons", "gain"})
    if (r[k] && !(y.finite_or(r, k, p, 0.0) >= 0.0)) y.fail(r[k], p + k, "must be >= 0");
  parse_optics(y, r, o);
  if (o.blur_sigma_px > 50.0) y.fail(r["blur_sigma_px"], p + "blur_sigma_px", "must be <= 50");
  if (o.isp_blur_sigma_px > 50.0) y.fail(r["isp_blur_sigma_px"], p + "isp_blur_sigma_px", "must be <= 50");
}

// image_format, jpeg_quality and the distractors.
void parse_output(const YamlFile& y, const YAML::Node& root, SimulationScene& s) {
  if (const YAML::Node f = root["image_format"]) {
    const auto v = y.scalar(f, "image_format");
    if (v == "png")
      s.image_format = SimulationScene::ImageFormat::kPng;
    else if (v == "jpeg")
      s.image_format = SimulationScene::ImageFormat::kJpeg;
    else
      y.fail(f, "image_format", "must be png or jpeg, found '" + v + "'");
  }
  if (const YAML::Node q = root["jpeg_quality"]) {
    s.jpeg_quality = y.integer(q, "jpeg_quality");
    if (s.jpeg_quality < 1 || s.jpeg_quality > 100) y.fail(q, "jpeg_quality", "must be in [1, 100]");
  }
  if (s.image_format == SimulationScene::ImageFormat::kJpeg && s.render.bit_depth != 8)
    y.fail(root["image_format"] ? root["image_format"] : root, "image_format", "jpeg needs render.bit_depth 8");
  if (const YAML::Node d = root["distractors"]) {
    if (!d.IsSequence()) y.fail(d, "distractors", "must be a sequence");
    s.render.distractors.clear();
    for (std::size_t i = 0; i < d.size(); ++i)
      s.render.distractors.push_back(parse_distractor(y, d[i], "distractors[" + std::to_string(i) + "].", s.leds));
  }
  for (const auto& dd : s.render.distractors)
    if (dd.kind == Distractor::Kind::kReflection && dd.source_lamp >= s.leds.lamps.size())
      y.fail(root, "distractors", "a reflection's source lamp is not in the map (redefine distractors)");
}

}  // namespace

SimulationScene load_simulation_scene(const std::string& path) {
  const YamlFile y = detail::parse_yaml_file(path, "scene");
  const YAML::Node& root = y.root;
  const fs::path dir = fs::path(path).parent_path();
  SimulationScene s = detail::grid_walk();
  if (root["preset"]) {
    const auto name = y.scalar(root["preset"], "preset");
    try {
      s = simulation_preset(name);
    } catch (const std::invalid_argument& e) {
      y.fail(root["preset"], "preset", e.what());
    }
  }
  s.name = root["name"] ? y.scalar(root["name"], "name") : fs::path(path).stem().string();

  // Camera: a calibration file (any form dataset.hpp reads), then inline keys.
  if (root["camera_file"]) {
    const auto f = (dir / y.scalar(root["camera_file"], "camera_file")).string();
    s.camera = load_camera(f);
  }
  if (root["camera"]) {
    if (!root["camera"].IsMap()) y.fail(root["camera"], "camera", "must be a map");
    parse_camera(y, root["camera"], s.camera);
  }
  parse_lamps(y, root, dir, s);
  if (const YAML::Node t = root["trajectory"]) parse_trajectory(y, t, s);
  s.start_time_s = y.finite_or(root, "start_time_s", "", s.start_time_s);
  if (!(s.start_time_s >= 0.0) || s.start_time_s > 1e9)
    y.fail(root["start_time_s"], "start_time_s", "must be in [0, 1e9]");
  if (const YAML::Node im = root["imu"]) parse_imu(y, im, s);
  if (const YAML::Node r = root["render"]) parse_render(y, r, s.render);
  parse_output(y, root, s);
  return s;
}

}  // namespace vlcloc
