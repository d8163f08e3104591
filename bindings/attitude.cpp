// Python bindings of include/vlcloc/attitude.hpp: the angle sensor's conventions.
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

void bind_attitude(py::module_& m) {
  // ---- Attitude --------------------------------------------------------------------
  m.def("rot_x", &rot_x, py::arg("angle_rad"), "Rotation matrix about x.");
  m.def("rot_y", &rot_y, py::arg("angle_rad"), "Rotation matrix about y.");
  m.def("rot_z", &rot_z, py::arg("angle_rad"), "Rotation matrix about z.");
  m.def("wrap_2pi", &wrap_2pi, py::arg("angle_rad"), "Wraps an angle to [0, 2 pi).");
  m.def("wrap_pi", &wrap_pi, py::arg("angle_rad"), "Wraps an angle to (-pi, pi].");
  m.def("enu_from_map", &enu_from_map, py::arg("map_north_rad"),
        "R_enu_map = Rz(-map_north): the map's +Y points at bearing map_north (eastward positive).");
  m.def("map_from_enu", &map_from_enu, py::arg("map_north_rad"), "R_map_enu = Rz(map_north).");
  m.def("bearing_enu", &bearing_enu, py::arg("d_enu"),
        "Bearing of a horizontal ENU direction, clockwise from north, in [0, 2 pi).");
  m.def("up_in_camera", &up_in_camera, py::arg("R_map_cam"), "Map +z (up) in the camera frame.");

  py::class_<AndroidOrientation>(m, "AndroidOrientation",
                                 "Android SensorManager.getOrientation angles of the device (radians).")
      .def(py::init([](double azimuth_rad, double pitch_rad, double roll_rad) {
             return AndroidOrientation{azimuth_rad, pitch_rad, roll_rad};
           }),
           py::arg("azimuth_rad") = 0.0, py::arg("pitch_rad") = 0.0, py::arg("roll_rad") = 0.0)
      .def_readwrite("azimuth_rad", &AndroidOrientation::azimuth_rad, "Heading of device +y, clockwise from north.")
      .def_readwrite("pitch_rad", &AndroidOrientation::pitch_rad, "About -x, in [-pi/2, pi/2].")
      .def_readwrite("roll_rad", &AndroidOrientation::roll_rad, "About y, in (-pi, pi].")
      .def("__repr__", [](const AndroidOrientation& o) {
        std::ostringstream os;
        os << "AndroidOrientation(azimuth_rad=" << o.azimuth_rad << ", pitch_rad=" << o.pitch_rad
           << ", roll_rad=" << o.roll_rad << ")";
        return os.str();
      });
  m.def("android_orientation", &android_orientation, py::arg("R_enu_dev"),
        "getOrientation's angles of the device attitude R_enu_dev.");
  m.def("enu_from_android", &enu_from_android, py::arg("orientation"), "R_enu_dev = Rz(-azimuth) Rx(-pitch) Ry(roll).");

  py::class_<DeviceMounting>(m, "DeviceMounting", "How the camera sits in the device: R_dev_cam.")
      .def(py::init([](const Eigen::Matrix3d& R) { return DeviceMounting{R}; }),
           py::arg("R_dev_cam") = Eigen::Matrix3d(Eigen::Matrix3d::Identity()))
      .def_readwrite("R_dev_cam", &DeviceMounting::R_dev_cam, "Camera-frame -> device-frame rotation.")
      .def_static("screen_camera", &DeviceMounting::screen_camera, "Screen-side camera (identity), the default.")
      .def_static("back_camera", &DeviceMounting::back_camera, "Back camera of a phone held screen-down.");

  py::class_<PatentAngles>(m, "PatentAngles",
                           "The patent's angles: tilt (optical axis from the vertical), AZIMUTH and ROLL as the "
                           "Android angle sensor reports them; pitch kept so the attitude round-trips. Radians.")
      .def(py::init([](double tilt_rad, double azimuth_rad, double roll_rad, double pitch_rad) {
             return PatentAngles{tilt_rad, azimuth_rad, roll_rad, pitch_rad};
           }),
           py::arg("tilt_rad") = 0.0, py::arg("azimuth_rad") = 0.0, py::arg("roll_rad") = 0.0,
           py::arg("pitch_rad") = 0.0)
      .def_readwrite("tilt_rad", &PatentAngles::tilt_rad)
      .def_readwrite("azimuth_rad", &PatentAngles::azimuth_rad)
      .def_readwrite("roll_rad", &PatentAngles::roll_rad)
      .def_readwrite("pitch_rad", &PatentAngles::pitch_rad)
      .def("__repr__", [](const PatentAngles& a) {
        std::ostringstream os;
        os << "PatentAngles(tilt_rad=" << a.tilt_rad << ", azimuth_rad=" << a.azimuth_rad << ", roll_rad=" << a.roll_rad
           << ", pitch_rad=" << a.pitch_rad << ")";
        return os.str();
      });
  m.def("patent_angles_from_attitude", &patent_angles_from_attitude, py::arg("R_enu_cam"),
        py::arg("mount") = DeviceMounting{}, "The patent's angles of a camera attitude R_enu_cam.");
  m.def("attitude_from_patent_angles", &attitude_from_patent_angles, py::arg("angles"),
        py::arg("mount") = DeviceMounting{}, "R_enu_cam from the patent's angles (inverse of the above).");

  py::class_<AttitudeMeasurement>(m, "AttitudeMeasurement",
                                  "The angle sensor's camera attitude in the map frame, with its accuracy: gravity "
                                  "(tilt) accurate, yaw from a noisy compass.")
      .def(py::init([](const Eigen::Matrix3d& R, double gs, double ys, bool has_yaw) {
             return AttitudeMeasurement{R, gs, ys, has_yaw};
           }),
           py::arg("R_map_cam") = Eigen::Matrix3d(Eigen::Matrix3d::Identity()),
           py::arg("gravity_sigma_rad") = deg_to_rad(0.3), py::arg("yaw_sigma_rad") = deg_to_rad(3.0),
           py::arg("has_yaw") = true)
      .def_readwrite("R_map_cam", &AttitudeMeasurement::R_map_cam, "Measured camera attitude, map frame.")
      .def_readwrite("gravity_sigma_rad", &AttitudeMeasurement::gravity_sigma_rad, "1 sigma per tilt axis.")
      .def_readwrite("yaw_sigma_rad", &AttitudeMeasurement::yaw_sigma_rad, "1 sigma of the compass.")
      .def_readwrite("has_yaw", &AttitudeMeasurement::has_yaw, "False: only gravity is meaningful.")
      .def("__repr__", [](const AttitudeMeasurement& a) {
        std::ostringstream os;
        os << "AttitudeMeasurement(q_wxyz=" << fmt_vec(quat_to_wxyz(Eigen::Quaterniond(a.R_map_cam)))
           << ", gravity_sigma_rad=" << a.gravity_sigma_rad << ", yaw_sigma_rad=" << a.yaw_sigma_rad
           << ", has_yaw=" << (a.has_yaw ? "True" : "False") << ")";
        return os.str();
      });
}

}  // namespace vlcloc::python
