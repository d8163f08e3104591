// Python bindings of include/vlcloc/observation.hpp: LampObservation.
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

void bind_observation(py::module_& m) {
  // ---- Observation -----------------------------------------------------------------
  py::class_<LampObservation>(m, "LampObservation",
                              "What the solvers take per lamp: its image conic in ideal (undistorted) pixels, the "
                              "matched lamp's position and radius, optionally the raw rim points.")
      .def(py::init([](const ImageConic& conic, const Eigen::Vector3d& pos, double radius, const py::object& rim) {
             LampObservation o;
             o.conic = conic;
             o.lamp_position_m = pos;
             o.lamp_radius_m = radius;
             if (!rim.is_none()) o.rim_points_px = numpy_to_points(rim);
             return o;
           }),
           py::arg("conic") = ImageConic{}, py::arg("lamp_position_m") = Eigen::Vector3d(Eigen::Vector3d::Zero()),
           py::arg("lamp_radius_m") = 0.0, py::arg("rim_points_px") = py::none(),
           "rim_points_px: N x 2 raw (distorted) pixels, optional (the refinement uses them).")
      .def_readwrite("conic", &LampObservation::conic, "Conic in undistorted pixels (ideal camera K).")
      .def_readwrite("lamp_position_m", &LampObservation::lamp_position_m, "Lamp centre, map frame.")
      .def_readwrite("lamp_radius_m", &LampObservation::lamp_radius_m, "Lamp radius, metres.")
      .def_property(
          "rim_points_px", [](const LampObservation& o) { return points_to_numpy(o.rim_points_px); },
          [](LampObservation& o, const py::object& p) { o.rim_points_px = numpy_to_points(p); },
          "N x 2 raw rim pixels (a copy).")
      .def_readwrite("center_px", &LampObservation::center_px,
                     "A centre-only lamp's measured centre, raw pixels (the refinement then fits this point "
                     "instead of rim points); None for a lamp with a conic.")
      .def("__repr__", [](const LampObservation& o) {
        std::ostringstream os;
        os << "LampObservation(lamp_position=" << fmt_vec(o.lamp_position_m) << ", lamp_radius=" << o.lamp_radius_m
           << ", rim_points=" << o.rim_points_px.size() << ")";
        return os.str();
      });
}

}  // namespace vlcloc::python
