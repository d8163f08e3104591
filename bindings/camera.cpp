// Python bindings of include/vlcloc/camera.hpp: Camera, its distortion and projections.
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

void bind_camera(py::module_& m) {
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
          [](const Camera& c, const Eigen::Vector2d& px) { return undistort_to_normalized(c, px); }, py::arg("px"),
          "Distorted pixel -> undistorted normalised point (x/z, y/z), or None if it fails.")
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
}

}  // namespace vlcloc::python
