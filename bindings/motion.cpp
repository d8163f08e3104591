// Python bindings: the camera's motion over a frame's readout (motion.hpp).
#include "bind.hpp"

#include <vlcloc/motion.hpp>

#include <pybind11/stl.h>

#include <sstream>

namespace vlcloc::python {

void bind_motion(py::module_& m) {
  auto rm = py::class_<ReadoutMotion>(
      m, "ReadoutMotion",
      "The camera's motion over one frame's readout relative to its pose at the timestamp: "
      "R(tau) = R(0) rotation_at(tau), t(tau) = t(0) + velocity_mps tau (docs/localizer.md, Time model).");
  def_kwargs_init<ReadoutMotion>(rm);
  rm.def_readwrite("rotation_tau_s", &ReadoutMotion::rotation_tau_s,
                   "Sample times (s after the timestamp, increasing) of the relative rotation.")
      .def_property(
          "rotation",
          [](const ReadoutMotion& r) {
            std::vector<Eigen::Vector4d> out;
            for (const auto& q : r.rotation) out.push_back(quat_to_wxyz(q));
            return out;
          },
          [](ReadoutMotion& r, const std::vector<Eigen::Vector4d>& qs) {
            r.rotation.clear();
            for (const auto& q : qs) r.rotation.push_back(wxyz_to_quat(q));
          },
          "R_cam(0)_cam(tau) at rotation_tau_s, each [w, x, y, z] (slerped between, held beyond).")
      .def_readwrite("angular_velocity_rad_s", &ReadoutMotion::angular_velocity_rad_s,
                     "Camera-frame rotation rate used when there are no rotation samples.")
      .def_readwrite("velocity_mps", &ReadoutMotion::velocity_mps, "Optical centre's velocity, map frame.")
      .def_readwrite("velocity_covariance", &ReadoutMotion::velocity_covariance, "3x3, (m/s)^2.")
      .def_readwrite("fit_velocity", &ReadoutMotion::fit_velocity,
                     "True: velocity_mps and velocity_covariance are a prior and refine_pose fits the velocity; "
                     "false: the velocity is measured and held.")
      .def_readwrite("source", &ReadoutMotion::source, "Where the rotation and velocity came from.")
      .def("rotation_at", &ReadoutMotion::rotation_at, py::arg("tau_s"), "R_cam(0)_cam(tau) as a 3x3 matrix.")
      .def("still", &ReadoutMotion::still, "True when the frame is one pose (no rotation, no velocity).")
      .def("valid", &ReadoutMotion::valid, "False for NaN/Inf or non-increasing sample times.")
      .def("__repr__", [](const ReadoutMotion& r) {
        std::ostringstream os;
        os << "ReadoutMotion(samples=" << r.rotation.size() << ", velocity_mps=" << fmt_vec(r.velocity_mps)
           << ", source='" << r.source << "')";
        return os.str();
      });

  auto ro = py::class_<ReadoutRotationOptions>(m, "ReadoutRotationOptions",
                                               "How readout_rotation_from_imu treats the imu.csv rows.");
  def_kwargs_init<ReadoutRotationOptions>(ro);
  ro.def_readwrite("max_jitter_rad", &ReadoutRotationOptions::max_jitter_rad,
                   "Above this per-row jitter a constant rate is fitted instead of interpolating.")
      .def_readwrite("rate_significance", &ReadoutRotationOptions::rate_significance,
                     "Chi-square (3 dof) tail probability for using the fitted rate.");

  m.def("readout_time_s", &readout_time_s, py::arg("camera"), py::arg("px"),
        "Seconds from the frame's timestamp to the start of exposure of raw pixel px's line.");
  m.def("readout_duration_s", &readout_duration_s, py::arg("camera"),
        "Seconds from line 0's exposure start to the last line's.");
  m.def(
      "readout_rotation_from_imu",
      [](const std::vector<AttitudeSample>& imu, std::int64_t t_ns, double readout_s, const ReadoutRotationOptions& o) {
        return readout_rotation_from_imu(imu, t_ns, readout_s, o);
      },
      py::arg("imu"), py::arg("frame_timestamp_ns"), py::arg("readout_duration_s"),
      py::arg("options") = ReadoutRotationOptions{},
      "The angle sensor's rotation over a frame's readout from imu.csv rows (AttitudeSample list), "
      "interpolated, never extrapolated; None when the rows do not bracket the readout.");
}

}  // namespace vlcloc::python
