// Geometry: Camera, Pose, Ellipse/ImageConic, conic fitting, attitude
// conventions, the LED map and LampObservation.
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

namespace {

DistortionCoeffs distortion_from(const Eigen::VectorXd& d) {
  if (d.size() > 8) throw py::value_error("distortion has at most 8 coefficients (k1 k2 p1 p2 k3 k4 k5 k6)");
  DistortionCoeffs out = DistortionCoeffs::Zero();
  out.head(d.size()) = d;
  return out;
}

std::optional<std::string> camera_problem(const Camera& c) {
  const auto e = validate(c);
  if (!e) return std::nullopt;
  return std::string(*e);
}

}  // namespace

void bind_geometry(py::module_& m) {
  // ---- Camera --------------------------------------------------------------------
  py::enum_<Readout>(m, "Readout", "Which way the rolling shutter reads the sensor.")
      .value("ROWS", Readout::kRows, "line k is image row k (top to bottom)")
      .value("COLUMNS", Readout::kColumns, "line k is image column k (left to right)");

  py::class_<Camera>(m, "Camera",
                     "Pinhole camera with OpenCV's 8-coefficient radial-tangential distortion and a rolling "
                     "shutter. Camera frame: x right, y down, z forward (OpenCV).")
      .def(py::init([](int width, int height, const Eigen::Matrix3d& K, const Eigen::VectorXd& distortion,
                       double line_time_s, Readout readout, double exposure_s) {
             Camera c;
             c.width = width;
             c.height = height;
             c.K = K;
             c.distortion = distortion_from(distortion);
             c.line_time_s = line_time_s;
             c.readout = readout;
             c.exposure_s = exposure_s;
             return c;
           }),
           py::arg("width") = 0, py::arg("height") = 0, py::arg("K") = Eigen::Matrix3d(Eigen::Matrix3d::Identity()),
           py::arg("distortion") = Eigen::VectorXd(Eigen::VectorXd::Zero(8)), py::arg("line_time_s") = 0.0,
           py::arg("readout") = Readout::kRows, py::arg("exposure_s") = 0.0,
           "K: 3x3 camera matrix; distortion: up to 8 OpenCV coefficients (k1 k2 p1 p2 k3 k4 k5 k6), "
           "missing ones are 0; line_time_s: start of exposure of line k+1 minus line k; exposure_s: "
           "exposure of one line (0 = unknown).")
      .def_readwrite("width", &Camera::width, "Image width, pixels.")
      .def_readwrite("height", &Camera::height, "Image height, pixels.")
      .def_readwrite("K", &Camera::K, "3x3 camera matrix.")
      .def_property(
          "distortion", [](const Camera& c) -> Eigen::VectorXd { return c.distortion; },
          [](Camera& c, const Eigen::VectorXd& d) { c.distortion = distortion_from(d); },
          "OpenCV distortion (k1, k2, p1, p2, k3, k4, k5, k6); assign up to 8 values.")
      .def_readwrite("line_time_s", &Camera::line_time_s, "Rolling-shutter line time, seconds.")
      .def_readwrite("readout", &Camera::readout, "Readout direction.")
      .def_readwrite("exposure_s", &Camera::exposure_s, "Exposure of one line, seconds (0 = unknown).")
      .def_property_readonly("fx", &Camera::fx, "Focal length along x, pixels.")
      .def_property_readonly("fy", &Camera::fy, "Focal length along y, pixels.")
      .def_property_readonly("cx", &Camera::cx, "Principal point x, pixels.")
      .def_property_readonly("cy", &Camera::cy, "Principal point y, pixels.")
      .def_property_readonly("principal_point", &Camera::principal_point, "(cx, cy), pixels.")
      .def_property_readonly("has_distortion", &Camera::has_distortion, "Any non-zero distortion coefficient.")
      .def_property_readonly("line_count", &Camera::line_count, "Number of lines the rolling shutter reads.")
      .def("validate", &camera_problem, "What makes the camera unusable, or None when it is valid.")
      .def(
          "project", [](const Camera& c, const Eigen::Vector3d& X) { return project(c, X); }, py::arg("X_cam"),
          "Camera-frame point -> distorted pixel (as cv::projectPoints), or None at/behind the camera.")
      .def(
          "project_points",
          [](const Camera& c, const py::object& X) {
            const auto pts = numpy_to_points3(X);
            py::array_t<double> px({static_cast<py::ssize_t>(pts.size()), py::ssize_t{2}});
            py::array_t<bool> ok(static_cast<py::ssize_t>(pts.size()));
            auto a = px.mutable_unchecked<2>();
            auto o = ok.mutable_unchecked<1>();
            for (std::size_t i = 0; i < pts.size(); ++i) {
              const auto p = project(c, pts[i]);
              const auto k = static_cast<py::ssize_t>(i);
              o(k) = p.has_value();
              a(k, 0) = p ? p->x() : 0.0;
              a(k, 1) = p ? p->y() : 0.0;
            }
            return py::make_tuple(px, ok);
          },
          py::arg("X_cam"),
          "N x 3 camera-frame points -> (N x 2 pixels, N bools). Points at/behind the camera give "
          "False and pixel (0, 0).")
      .def(
          "undistort_to_normalized",
          [](const Camera& c, const Eigen::Vector2d& px) { return undistort_to_normalized(c, px); },
          py::arg("px"), "Distorted pixel -> undistorted normalised point (x/z, y/z), or None if it fails.")
      .def(
          "undistort_pixel", [](const Camera& c, const Eigen::Vector2d& px) { return undistort_pixel(c, px); },
          py::arg("px"), "Distorted pixel -> the pixel an ideal camera with the same K sees, or None.")
      .def("__repr__", [](const Camera& c) {
        std::ostringstream os;
        os << "Camera(width=" << c.width << ", height=" << c.height << ", fx=" << c.fx() << ", fy=" << c.fy()
           << ", cx=" << c.cx() << ", cy=" << c.cy() << ", line_time_s=" << c.line_time_s
           << ", readout=" << (c.readout == Readout::kRows ? "ROWS" : "COLUMNS") << ", exposure_s=" << c.exposure_s
           << (c.has_distortion() ? ", distorted" : "") << ")";
        return os.str();
      });

  m.def("distort_normalized", &distort_normalized, py::arg("distortion"), py::arg("xn"),
        "Applies OpenCV's distortion (8 coefficients) to a normalised point.");
  m.def("normalized_to_pixel", &normalized_to_pixel, py::arg("K"), py::arg("xn"),
        "Normalised point -> pixel (K applied to [x y 1]), no distortion.");
  m.def("pixel_to_normalized", &pixel_to_normalized, py::arg("K"), py::arg("px"),
        "Pixel -> normalised point (K^-1), no distortion.");

  // ---- Pose ------------------------------------------------------------------------
  py::class_<Pose>(m, "Pose",
                   "Camera pose, camera-to-map: a camera-frame point X_c is at R @ X_c + t in the map frame; "
                   "t is the optical centre. quaternion() is numpy [w, x, y, z].")
      .def(py::init([](const Eigen::Matrix3d& R, const Eigen::Vector3d& t) { return Pose{R, t}; }),
           py::arg("R") = Eigen::Matrix3d(Eigen::Matrix3d::Identity()), py::arg("t") = Eigen::Vector3d(Eigen::Vector3d::Zero()),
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
      .def("__repr__", [](const Pose& p) {
        return "Pose(t=" + fmt_vec(p.t) + ", q_wxyz=" + fmt_vec(quat_to_wxyz(p.quaternion())) + ")";
      });

  // ---- Conics ----------------------------------------------------------------------
  py::class_<Ellipse>(m, "Ellipse",
                      "Ellipse in pixels: centre, semi-axes a >= b > 0, angle of the major axis from the image x "
                      "axis towards +y (radians).")
      .def(py::init([](const Eigen::Vector2d& center, double semi_major, double semi_minor, double angle_rad) {
             return Ellipse{center, semi_major, semi_minor, angle_rad};
           }),
           py::arg("center") = Eigen::Vector2d(Eigen::Vector2d::Zero()), py::arg("semi_major") = 0.0, py::arg("semi_minor") = 0.0,
           py::arg("angle_rad") = 0.0)
      .def_readwrite("center", &Ellipse::center, "Centre, pixels.")
      .def_readwrite("semi_major", &Ellipse::semi_major, "Semi-major axis a, pixels.")
      .def_readwrite("semi_minor", &Ellipse::semi_minor, "Semi-minor axis b, pixels.")
      .def_readwrite("angle_rad", &Ellipse::angle_rad, "Major-axis angle, radians.")
      .def("point_at", &Ellipse::point_at, py::arg("theta"), "The point at parameter angle theta (radians).")
      .def("__repr__", [](const Ellipse& e) {
        std::ostringstream os;
        os << "Ellipse(center=" << fmt_vec(e.center) << ", semi_major=" << e.semi_major
           << ", semi_minor=" << e.semi_minor << ", angle_rad=" << e.angle_rad << ")";
        return os.str();
      });

  py::class_<ImageConic>(m, "ImageConic",
                         "Symmetric 3x3 conic matrix C (x^T C x = 0 on the conic, x = (u, v, 1)), normalised: "
                         "unit Frobenius norm, x^T C x < 0 inside an ellipse.")
      .def(py::init([](const Eigen::Matrix3d& C) { return ImageConic{C}; }), py::arg("C") = Eigen::Matrix3d(Eigen::Matrix3d::Zero()),
           "Wraps C as given; use normalize_conic() to normalise an arbitrary matrix.")
      .def_readwrite("C", &ImageConic::C, "3x3 conic matrix.")
      .def("evaluate", &ImageConic::evaluate, py::arg("p"), "Algebraic value x^T C x of a pixel (< 0 inside).")
      .def("__repr__", [](const ImageConic& c) {
        const auto e = ellipse_from_conic(c);
        std::ostringstream os;
        os << "ImageConic(";
        if (e)
          os << "ellipse: center=" << fmt_vec(e->center) << ", a=" << e->semi_major << ", b=" << e->semi_minor
             << ", angle_rad=" << e->angle_rad;
        else
          os << "not an ellipse";
        os << ")";
        return os.str();
      });

  m.def("normalize_conic", &normalize_conic, py::arg("M"),
        "Symmetrises and normalises a conic matrix; None for a zero or non-finite matrix.");
  m.def("conic_from_ellipse", &conic_from_ellipse, py::arg("ellipse"), "Ellipse -> normalised conic.");
  m.def("ellipse_from_conic", &ellipse_from_conic, py::arg("conic"),
        "Conic -> Ellipse, or None when the conic is not a real ellipse.");
  m.def("disk_image_conic", &disk_image_conic, py::arg("K"), py::arg("map_from_cam"), py::arg("disk_center"),
        py::arg("radius"),
        "Exact image conic of a horizontal disk seen by an ideal pinhole camera K at pose map_from_cam; None "
        "when the camera lies in the disk's plane.");
  m.def("pole", &pole, py::arg("conic"), py::arg("line"),
        "Pole (pixel) of a homogeneous line w.r.t. the conic: C^-1 l; None at infinity or for a singular C.");
  m.def("polar", &polar, py::arg("conic"), py::arg("p"), "Polar line C x of a pixel (homogeneous 3-vector).");
  m.def("vanishing_line", &vanishing_line, py::arg("K"), py::arg("n_cam"),
        "Vanishing line K^-T n of planes with normal n_cam (camera frame).");
  m.def("sampson_distance", &sampson_distance, py::arg("conic"), py::arg("p"),
        "Signed Sampson distance of a pixel to the conic, pixels (negative inside).");
  m.def(
      "sampson_distances",
      [](const ImageConic& c, const py::object& pts) {
        const auto p = numpy_to_points(pts);
        py::array_t<double> out(static_cast<py::ssize_t>(p.size()));
        auto a = out.mutable_unchecked<1>();
        for (std::size_t i = 0; i < p.size(); ++i) a(static_cast<py::ssize_t>(i)) = sampson_distance(c, p[i]);
        return out;
      },
      py::arg("conic"), py::arg("points"), "Sampson distances of N x 2 pixels to the conic (N floats).");
  m.def(
      "fit_conic_direct", [](const py::object& pts) { return fit_conic_direct(numpy_to_points(pts)); },
      py::arg("points"),
      "Direct least-squares ellipse fit (Fitzgibbon/Halir-Flusser) to N >= 5 pixels (N x 2); None when no "
      "ellipse fits.");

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
  m.def("up_in_camera", &up_in_camera, py::arg("R_world_cam"), "World +z (up) in the camera frame.");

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
  m.def("enu_from_android", &enu_from_android, py::arg("orientation"),
        "R_enu_dev = Rz(-azimuth) Rx(-pitch) Ry(roll).");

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
        os << "PatentAngles(tilt_rad=" << a.tilt_rad << ", azimuth_rad=" << a.azimuth_rad
           << ", roll_rad=" << a.roll_rad << ", pitch_rad=" << a.pitch_rad << ")";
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
           py::arg("R_map_cam") = Eigen::Matrix3d(Eigen::Matrix3d::Identity()), py::arg("gravity_sigma_rad") = deg_to_rad(0.3),
           py::arg("yaw_sigma_rad") = deg_to_rad(3.0), py::arg("has_yaw") = true)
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

  // ---- LED map ---------------------------------------------------------------------
  py::class_<Lamp>(m, "Lamp", "A ceiling lamp: a horizontal disk facing down, PWM-modulated.")
      .def(py::init([](std::string id, const Eigen::Vector3d& position, double radius, double f, double duty,
                       bool surveyed) { return Lamp{std::move(id), position, radius, f, duty, surveyed}; }),
           py::arg("id") = "", py::arg("position") = Eigen::Vector3d(Eigen::Vector3d::Zero()), py::arg("radius") = 0.0,
           py::arg("frequency_hz") = 0.0, py::arg("duty_cycle") = 0.5, py::arg("surveyed") = true)
      .def_readwrite("id", &Lamp::id)
      .def_readwrite("position", &Lamp::position, "Centre of the emitting disk, map frame, metres.")
      .def_readwrite("radius", &Lamp::radius, "Disk radius, metres.")
      .def_readwrite("frequency_hz", &Lamp::frequency_hz, "PWM frequency.")
      .def_readwrite("duty_cycle", &Lamp::duty_cycle, "Fraction of each period the lamp is on.")
      .def_readwrite("surveyed", &Lamp::surveyed,
                     "leds.yaml `surveyed` (default True): the position is measured; False: a rough prior a survey "
                     "may move. Localization ignores it.")
      .def(
          "validate", [](const Lamp& l) { return validate(l); }, "What is wrong with the lamp, or None.")
      .def("__repr__", [](const Lamp& l) {
        std::ostringstream os;
        os << "Lamp(id='" << l.id << "', position=" << fmt_vec(l.position) << ", radius=" << l.radius
           << ", frequency_hz=" << l.frequency_hz << ", duty_cycle=" << l.duty_cycle << ")";
        return os.str();
      });

  py::class_<LedMap>(m, "LedMap",
                     "The LED map (leds.yaml). `lamps` returns a copy: assign a whole list to change it.")
      .def(py::init([](const std::vector<Lamp>& lamps, double map_north_rad) { return LedMap{map_north_rad, lamps}; }),
           py::arg("lamps") = std::vector<Lamp>{}, py::arg("map_north_rad") = 0.0)
      .def_readwrite("map_north_rad", &LedMap::map_north_rad, "Bearing of the map's +Y axis from north, eastward +.")
      .def_readwrite("lamps", &LedMap::lamps, "The lamps (a copy; assign a list to replace).")
      .def("index_of", &LedMap::index_of, py::arg("id"), "Index of the lamp with this id, or None.")
      .def(
          "find",
          [](const LedMap& mp, const std::string& id) -> std::optional<Lamp> {
            const Lamp* l = mp.find(id);
            if (!l) return std::nullopt;
            return *l;
          },
          py::arg("id"), "The lamp with this id (a copy), or None.")
      .def(
          "validate", [](const LedMap& mp) { return validate(mp); }, "The first problem of the map, or None.")
      .def("__len__", [](const LedMap& mp) { return mp.lamps.size(); })
      .def("__repr__", [](const LedMap& mp) {
        std::ostringstream os;
        os << "LedMap(" << mp.lamps.size() << " lamps, map_north_rad=" << mp.map_north_rad << ")";
        return os.str();
      });

  // ---- Observation -----------------------------------------------------------------
  py::class_<LampObservation>(m, "LampObservation",
                              "What the solvers take per lamp: its image conic in ideal (undistorted) pixels, the "
                              "matched lamp's position and radius, optionally the raw rim points.")
      .def(py::init([](const ImageConic& conic, const Eigen::Vector3d& pos, double radius, const py::object& rim) {
             LampObservation o;
             o.conic = conic;
             o.lamp_position = pos;
             o.lamp_radius = radius;
             if (!rim.is_none()) o.rim_points_px = numpy_to_points(rim);
             return o;
           }),
           py::arg("conic") = ImageConic{}, py::arg("lamp_position") = Eigen::Vector3d(Eigen::Vector3d::Zero()),
           py::arg("lamp_radius") = 0.0, py::arg("rim_points_px") = py::none(),
           "rim_points_px: N x 2 raw (distorted) pixels, optional (the refinement uses them).")
      .def_readwrite("conic", &LampObservation::conic, "Conic in undistorted pixels (ideal camera K).")
      .def_readwrite("lamp_position", &LampObservation::lamp_position, "Lamp centre, map frame.")
      .def_readwrite("lamp_radius", &LampObservation::lamp_radius, "Lamp radius, metres.")
      .def_property(
          "rim_points_px", [](const LampObservation& o) { return points_to_numpy(o.rim_points_px); },
          [](LampObservation& o, const py::object& p) { o.rim_points_px = numpy_to_points(p); },
          "N x 2 raw rim pixels (a copy).")
      .def_readwrite("center_px", &LampObservation::center_px,
                     "A centre-only lamp's measured centre, raw pixels (the refinement then fits this point "
                     "instead of rim points); None for a lamp with a conic.")
      .def("__repr__", [](const LampObservation& o) {
        std::ostringstream os;
        os << "LampObservation(lamp_position=" << fmt_vec(o.lamp_position) << ", lamp_radius=" << o.lamp_radius
           << ", rim_points=" << o.rim_points_px.size() << ")";
        return os.str();
      });
}

}  // namespace vlcloc::python
