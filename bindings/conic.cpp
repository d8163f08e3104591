// Python bindings of include/vlcloc/conic.hpp and conic_fit.hpp: Ellipse, ImageConic, conic fitting.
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

void bind_conic(py::module_& m) {
  // ---- Conics ----------------------------------------------------------------------
  py::class_<Ellipse>(m, "Ellipse",
                      "Ellipse in pixels: centre, semi-axes a >= b > 0, angle of the major axis from the image x "
                      "axis towards +y (radians).")
      .def(py::init([](const Eigen::Vector2d& center, double semi_major, double semi_minor, double angle_rad) {
             return Ellipse{center, semi_major, semi_minor, angle_rad};
           }),
           py::arg("center_px") = Eigen::Vector2d(Eigen::Vector2d::Zero()), py::arg("semi_major_px") = 0.0,
           py::arg("semi_minor_px") = 0.0, py::arg("angle_rad") = 0.0)
      .def_readwrite("center_px", &Ellipse::center_px, "Centre, pixels.")
      .def_readwrite("semi_major_px", &Ellipse::semi_major_px, "Semi-major axis a, pixels.")
      .def_readwrite("semi_minor_px", &Ellipse::semi_minor_px, "Semi-minor axis b, pixels.")
      .def_readwrite("angle_rad", &Ellipse::angle_rad, "Major-axis angle, radians.")
      .def("point_at", &Ellipse::point_at, py::arg("theta"), "The point at parameter angle theta (radians).")
      .def("__repr__", [](const Ellipse& e) {
        std::ostringstream os;
        os << "Ellipse(center=" << fmt_vec(e.center_px) << ", semi_major=" << e.semi_major_px
           << ", semi_minor=" << e.semi_minor_px << ", angle_rad=" << e.angle_rad << ")";
        return os.str();
      });

  py::class_<ImageConic>(m, "ImageConic",
                         "Symmetric 3x3 conic matrix C (x^T C x = 0 on the conic, x = (u, v, 1)), normalised: "
                         "unit Frobenius norm, x^T C x < 0 inside an ellipse.")
      .def(py::init([](const Eigen::Matrix3d& C) { return ImageConic{C}; }),
           py::arg("C") = Eigen::Matrix3d(Eigen::Matrix3d::Zero()),
           "Wraps C as given; use normalize_conic() to normalise an arbitrary matrix.")
      .def_readwrite("C", &ImageConic::C, "3x3 conic matrix.")
      .def("evaluate", &ImageConic::evaluate, py::arg("p"), "Algebraic value x^T C x of a pixel (< 0 inside).")
      .def("__repr__", [](const ImageConic& c) {
        const auto e = ellipse_from_conic(c);
        std::ostringstream os;
        os << "ImageConic(";
        if (e)
          os << "ellipse: center=" << fmt_vec(e->center_px) << ", a=" << e->semi_major_px << ", b=" << e->semi_minor_px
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
  m.def("disk_image_conic", &disk_image_conic, py::arg("K"), py::arg("map_from_cam"), py::arg("disk_center_m"),
        py::arg("radius_m"),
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
}

}  // namespace vlcloc::python
