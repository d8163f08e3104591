// Python bindings of include/vlcloc/localizer.hpp: the Localizer.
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

namespace {

std::optional<Eigen::Quaterniond> optional_quat(const std::optional<Eigen::Vector4d>& q) {
  if (!q) return std::nullopt;
  return wxyz_to_quat(*q);
}

}  // namespace

void bind_localizer(py::module_& m) {
  // ---- Localizer ----------------------------------------------------------------------------
  py::enum_<SolverChoice>(m, "SolverChoice", "Which solver family the Localizer uses.")
      .value("PATENT", SolverChoice::kPatent, "the patent's closed form; orientation from the sensor")
      .value("EXACT", SolverChoice::kExact, "the exact gravity-aware closed forms")
      .value("REFINED", SolverChoice::kRefined, "exact, then the Ceres refinement (exact without Ceres)");
  py::enum_<LocalizationMethod>(m, "LocalizationMethod", "The method that produced a pose.")
      .value("NONE", LocalizationMethod::kNone)
      .value("PATENT", LocalizationMethod::kPatent)
      .value("TWO_LAMP_GRAVITY", LocalizationMethod::kTwoLampGravity)
      .value("MULTI_LAMP_GRAVITY", LocalizationMethod::kMultiLampGravity)
      .value("ONE_LAMP_COMPASS", LocalizationMethod::kOneLampCompass)
      .value("PNP_NO_ATTITUDE", LocalizationMethod::kPnpNoAttitude)
      .value("MIXED_CONICS_CENTRES", LocalizationMethod::kMixedConicsCentres)
      .value("PNP_CENTRES", LocalizationMethod::kPnpCentres)
      .value("UP2P_CENTRES", LocalizationMethod::kUp2pCentres)
      .def_property_readonly("text", [](LocalizationMethod x) { return std::string(to_string(x)); });
  m.def(
      "parse_solver_choice", [](const std::string& s) { return parse_solver_choice(s); }, py::arg("name"),
      "'patent', 'exact', 'refined' -> SolverChoice; None otherwise.");

  auto lo = py::class_<LocalizerOptions>(m, "LocalizerOptions", "Options of the Localizer (nested option structs).");
  def_kwargs_init<LocalizerOptions>(lo);
  lo.def_readwrite("solver", &LocalizerOptions::solver)
      .def_readwrite("decoder", &LocalizerOptions::decoder)
      .def_readwrite("exact", &LocalizerOptions::exact)
      .def_readwrite("refinement", &LocalizerOptions::refinement)
      .def_readwrite("patent", &LocalizerOptions::patent)
      .def_readwrite("gravity_sigma_rad", &LocalizerOptions::gravity_sigma_rad)
      .def_readwrite("yaw_sigma_rad", &LocalizerOptions::yaw_sigma_rad)
      .def_readwrite("use_tracking", &LocalizerOptions::use_tracking)
      .def_readwrite("full_search_every", &LocalizerOptions::full_search_every)
      .def_readwrite("use_border_lamps", &LocalizerOptions::use_border_lamps)
      .def_readwrite("per_line_motion", &LocalizerOptions::per_line_motion,
                     "The time model: each lamp seen from the pose at its lines' time (False: one pose).")
      .def_readwrite("track_max_gap_s", &LocalizerOptions::track_max_gap_s,
                     "The track's velocity only from poses at most this far apart in turn (and from this frame).")
      .def_readwrite("acceleration_sigma_mps2", &LocalizerOptions::acceleration_sigma_mps2)
      .def_readwrite("motion_significance", &LocalizerOptions::motion_significance,
                     "Chi-square (3 dof) tail probability for using the track's rotation rate (without the sensor).")
      .def_readwrite("new_track_velocity_sigma_mps", &LocalizerOptions::new_track_velocity_sigma_mps)
      .def_readwrite("min_lamps_to_fit_velocity", &LocalizerOptions::min_lamps_to_fit_velocity,
                     "Lamps (with a usable conic) from which a frame fits its velocity, the previous frame's as "
                     "the prior; 0: always held.")
      .def_readwrite("carry_yaw_offset", &LocalizerOptions::carry_yaw_offset,
                     "Carry the compass's yaw offset, measured by frames with 2+ lamps, along the track.")
      .def_readwrite("yaw_offset_drift_rad_per_sqrt_s", &LocalizerOptions::yaw_offset_drift_rad_per_sqrt_s,
                     "The carried offset's uncertainty grows by this times sqrt(its age in s).")
      .def_readwrite("carry_tilt_offset", &LocalizerOptions::carry_tilt_offset,
                     "Carry the angle sensor's tilt offset, measured by refined frames with 2+ lamps and gravity, "
                     "along the track while its rotation is gyro grade (docs/localizer.md, 'Tilt offset').")
      .def_readwrite("tilt_offset_drift_rad_per_sqrt_s", &LocalizerOptions::tilt_offset_drift_rad_per_sqrt_s,
                     "The carried tilt offset's uncertainty grows by this times sqrt(its age in s), per axis.");

  py::class_<LocalizationResult>(m, "LocalizationResult",
                                 "One frame's pose, or why there is none (reason, why). Never raises per frame.")
      .def_readonly("reason", &LocalizationResult::reason)
      .def_readonly("why", &LocalizationResult::why, "What happened, in one line (also on success).")
      .def_readonly("timestamp_ns", &LocalizationResult::timestamp_ns)
      .def_readonly("map_from_cam", &LocalizationResult::map_from_cam, "Camera-to-map pose (valid when ok).")
      .def_property_readonly(
          "position_m", [](const LocalizationResult& r) -> Eigen::Vector3d { return r.map_from_cam.t; },
          "Optical centre in the map frame (map_from_cam.t).")
      .def_property_readonly(
          "quaternion", [](const LocalizationResult& r) { return quat_to_wxyz(r.map_from_cam.quaternion()); },
          "q_map_cam as [w, x, y, z].")
      .def_readonly("covariance", &LocalizationResult::covariance,
                    "6x6 over (x, y, z, rot x, rot y, rot z), map frame, rotation on the left.")
      .def_readonly("method", &LocalizationResult::method)
      .def_readonly("refined", &LocalizationResult::refined)
      .def_readonly("lamp_ids", &LocalizationResult::lamp_ids)
      .def_readonly("centre_lamps_used", &LocalizationResult::centre_lamps_used,
                    "Of lamp_ids, the lamps used by their centre only (no usable conic).")
      .def_readonly("lamps_detected", &LocalizationResult::lamps_detected)
      .def_readonly("lamps_matched", &LocalizationResult::lamps_matched)
      .def_readonly("residual_px", &LocalizationResult::residual_px)
      .def_readonly("refinement_cost", &LocalizationResult::refinement_cost,
                    "The refinement's final cost (the closed form's where it was kept), 0 without refinement.")
      .def_readonly("position_sigma_m", &LocalizationResult::position_sigma_m)
      .def_readonly("decode_ms", &LocalizationResult::decode_ms)
      .def_readonly("solve_ms", &LocalizationResult::solve_ms)
      .def_readonly("decode", &LocalizationResult::decode, "What the decoder saw.")
      .def_readonly("readout_motion", &LocalizationResult::readout_motion,
                    "The camera's motion over the readout the solution used (ReadoutMotion).")
      .def_property_readonly("ok", &LocalizationResult::ok)
      .def("__bool__", &LocalizationResult::ok)
      .def("__repr__", [](const LocalizationResult& r) {
        std::ostringstream os;
        os << "LocalizationResult(" << reason_name(r.reason);
        if (r.ok())
          os << ", t=" << fmt_vec(r.map_from_cam.t) << ", method=" << to_string(r.method)
             << ", refined=" << (r.refined ? "True" : "False") << ", lamps=" << r.lamp_ids.size()
             << ", sigma_m=" << r.position_sigma_m;
        os << ", why='" << r.why << "')";
        return os.str();
      });

  py::class_<LocalizerTrack::LampSighting>(m, "LampSighting",
                                           "A lamp seen alone: the camera position at its mean readout time.")
      .def_readonly("lamp_id", &LocalizerTrack::LampSighting::lamp_id)
      .def_readonly("time_s", &LocalizerTrack::LampSighting::time_s, "Timestamp + the lamp's mean readout time, s.")
      .def_readonly("camera_position_m", &LocalizerTrack::LampSighting::camera_position_m)
      .def_readonly("sigma_m", &LocalizerTrack::LampSighting::sigma_m, "Its range precision, 1 sigma.");

  py::class_<LocalizerTrack::YawOffset>(m, "YawOffset",
                                        "The compass's yaw offset: the lamps' yaw minus the angle sensor's.")
      .def_readonly("timestamp_ns", &LocalizerTrack::YawOffset::timestamp_ns)
      .def_readonly("offset_rad", &LocalizerTrack::YawOffset::offset_rad)
      .def_readonly("variance_rad2", &LocalizerTrack::YawOffset::variance_rad2);

  py::class_<LocalizerTrack>(m, "LocalizerTrack",
                             "Tracking state of one camera stream (owned by the caller; one per stream).")
      .def(py::init<>())
      .def_readonly("previous", &LocalizerTrack::previous, "The previous frame's DecodeResult, or None.")
      .def_readonly("sightings", &LocalizerTrack::sightings,
                    "The last frame's lamps seen one by one (the velocity across frames).")
      .def_readonly("yaw_offset", &LocalizerTrack::yaw_offset,
                    "The compass's yaw offset carried along the track (YawOffset), or None.")
      .def_readwrite("frames_since_full_search", &LocalizerTrack::frames_since_full_search)
      .def(
          "reset", [](LocalizerTrack& t) { t = LocalizerTrack{}; }, "Forgets the previous frame.");

  m.def(
      "localize_lamps",
      [](const Camera& c, const LedMap& mp, const DecodeResult& d, const std::optional<Eigen::Vector4d>& q,
         const LocalizerOptions& o) {
        const auto qq = optional_quat(q);
        py::gil_scoped_release release;
        return localize_lamps(c, mp, d, qq, o);
      },
      py::arg("camera"), py::arg("map"), py::arg("decoded"), py::arg("q_enu_cam") = py::none(),
      py::arg("options") = LocalizerOptions{},
      "Solves a pose from an already decoded frame. q_enu_cam: the angle sensor's R_enu_cam as [w, x, y, z].");

  py::class_<Localizer>(m, "Localizer",
                        "Per-frame localizer: decode, choose the solver by what is in view, refine. localize() "
                        "is thread-safe and releases the GIL.")
      .def(py::init<Camera, LedMap, LocalizerOptions>(), py::arg("camera"), py::arg("map"),
           py::arg("options") = LocalizerOptions{}, "Raises ValueError for an invalid camera or map.")
      .def(
          "localize",
          [](const Localizer& L, const py::object& image, std::int64_t t_ns, const std::optional<Eigen::Vector4d>& q,
             LocalizerTrack* track, const std::optional<ReadoutMotion>& sensor_rotation) {
            py::array holder;
            const ImageView v = numpy_to_view(image, holder);
            const auto qq = optional_quat(q);
            py::gil_scoped_release release;
            return L.localize(v, t_ns, qq, sensor_rotation, track);
          },
          py::arg("image"), py::arg("timestamp_ns") = 0, py::arg("q_enu_cam") = py::none(), py::arg("track") = nullptr,
          py::arg("sensor_rotation") = py::none(),
          "Pose of one frame. image: numpy H x W (x C), uint8/uint16; q_enu_cam: angle sensor R_enu_cam as "
          "[w, x, y, z] or None; track: a LocalizerTrack to track lamps between frames; sensor_rotation: "
          "the sensor's rotation over the readout (readout_rotation_from_imu) or None.")
      .def_property_readonly("camera", &Localizer::camera)
      .def_property_readonly("map", &Localizer::map)
      .def_property_readonly("options", &Localizer::options);
}

}  // namespace vlcloc::python
