// Python bindings of include/vlcloc/pose.hpp: the rigid Pose.
#include "bind.hpp"

#include <vlcloc/attitude.hpp>
#include <vlcloc/camera.hpp>
#include <vlcloc/conic.hpp>
#include <vlcloc/conic_fit.hpp>
#include <vlcloc/led_map.hpp>
#include <vlcloc/observation.hpp>
#include <vlcloc/pose.hpp>

#include <optional>

namespace vlcloc::python {

void bind_pose(py::module_& m) {
  // ---- Pose ------------------------------------------------------------------------
  py::class_<Pose>(m, "Pose",
                   "A rigid transform a_from_b; as a camera pose, camera-to-map: a camera-frame point X_c is at "
                   "R @ X_c + t in the map frame, t is the optical centre. a_from_b @ b_from_c = a_from_c. "
                   "quaternion() is numpy [w, x, y, z].")
      .def(py::init([](const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
             return Pose{R, t};
           }),
           py::arg("R") = Eigen::Matrix3d(Eigen::Matrix3d::Identity()),
           py::arg("t") = Eigen::Vector3d(Eigen::Vector3d::Zero()),
           "R: 3x3 rotation R_map_cam; t: optical centre in the map frame, metres.")
      .def_static(
          "from_quaternion",
          [](const Eigen::Vector4d& q_wxyz, const Eigen::Vector3d& t) {
            return Pose::from_quaternion(wxyz_to_quat(q_wxyz), t);
          },
          py::arg("q_wxyz"), py::arg("t"), "Pose from q_map_cam as [w, x, y, z] (normalised) and the optical centre.")
      .def_readwrite("R", &Pose::R, "3x3 rotation R_map_cam.")
      .def_readwrite("t", &Pose::t, "Optical centre in the map frame, metres.")
      .def(
          "quaternion", [](const Pose& p) { return quat_to_wxyz(p.quaternion()); },
          "q_map_cam as numpy [w, x, y, z] (unit).")
      .def("to_camera", &Pose::to_camera, py::arg("X_map"), "Map point -> camera frame: R^T (X - t).")
      .def("to_map", &Pose::to_map, py::arg("X_cam"), "Camera point -> map frame: R X + t.")
      .def("inverse", &Pose::inverse, "The inverse transform: cam_from_map of a map_from_cam.")
      .def(
          "__matmul__", [](const Pose& a_from_b, const Pose& b_from_c) { return a_from_b * b_from_c; },
          py::is_operator(), "Composition: a_from_b @ b_from_c = a_from_c.")
      .def("__repr__", [](const Pose& p) {
        return "Pose(t=" + fmt_vec(p.t) + ", q_wxyz=" + fmt_vec(quat_to_wxyz(p.quaternion())) + ")";
      });
}

}  // namespace vlcloc::python
