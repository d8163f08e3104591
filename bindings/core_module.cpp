// vlcloc._core: the compiled half of the Python package `vlcloc`.
// One translation unit per header (bindings/<header>.cpp defines bind_<header>, called
// below), to keep each pybind11 compile small; bind.hpp holds what they share.
#include "bind.hpp"

#include <vlcloc/common.hpp>
#include <vlcloc/dataset.hpp>
#include <vlcloc/version.hpp>

#include <Python.h>

namespace py = pybind11;
using namespace vlcloc;

namespace vlcloc::python {

// "Reason.OK", ...: the name the enum's binding below gives the value (so the names
// are listed once, there).
std::string reason_name(Reason r) { return py::str(py::cast(r)); }

}  // namespace vlcloc::python

PYBIND11_MODULE(_core, m) {
  m.doc() =
      "vlcloc: camera-based visible light positioning (compiled core). Units are SI and radians; "
      "quaternions are numpy [w, x, y, z]; pixel (0, 0) is the centre of the top-left pixel. "
      "Per-frame outcomes are values carrying a Reason; broken configuration raises.";

  py::enum_<Reason>(m, "Reason",
                    "Why a per-frame computation carries no value (Reason.OK when it does). "
                    "`reason.text` is the phrase the C++ library prints.")
      .value("OK", Reason::kOk)
      .value("INVALID_INPUT", Reason::kInvalidInput, "NaN/Inf, non-positive radius or focal length, ...")
      .value("DEGENERATE_GEOMETRY", Reason::kDegenerateGeometry,
             "lamps coincide, conic is not an ellipse, camera in the lamp plane")
      .value("NO_INTERSECTION", Reason::kNoIntersection, "the patent's two circles do not meet")
      .value("AMBIGUOUS", Reason::kAmbiguous, "a decision the method cannot make")
      .value("NOT_ENOUGH_LAMPS", Reason::kNotEnoughLamps, "fewer lamps in view than the method needs")
      .value("NO_ATTITUDE", Reason::kNoAttitude, "the method needs gravity/compass and none was given")
      .value("NO_LAMP", Reason::kNoLamp, "no lamp found in the frame")
      .value("UNKNOWN_LAMP", Reason::kUnknownLamp, "lamps found but none matched the map")
      .value("OUTLIER", Reason::kOutlier, "the solution failed a consistency check")
      .value("NOT_CONVERGED", Reason::kNotConverged, "an iterative method did not converge")
      .value("UNAVAILABLE", Reason::kUnavailable, "the component was not built (e.g. no Ceres)")
      .value("REJECTED", Reason::kRejected, "a refinement that did not improve the start was rejected")
      .def_property_readonly(
          "text", [](Reason r) { return std::string(to_string(r)); }, "The reason in words, e.g. 'no lamp in view'.");

  // DatasetError(ValueError) with the C++ exception's file, line, field, message.
  // The type object lives as long as the interpreter (module state, created once).
  static PyObject* dataset_error =
      PyErr_NewExceptionWithDoc("vlcloc._core.DatasetError",
                                "A broken configuration or dataset index. str(e) is 'FILE:LINE: FIELD: message'; "
                                "the attributes file, line (1-based, 0 when unknown), field and message "
                                "carry the parts.",
                                PyExc_ValueError, nullptr);
  m.attr("DatasetError") = py::handle(dataset_error);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const DatasetError& e) {
      py::object inst = py::reinterpret_borrow<py::object>(dataset_error)(py::str(e.what()));
      inst.attr("file") = e.file;
      inst.attr("line") = e.line;
      inst.attr("field") = e.field;
      inst.attr("message") = e.message;
      PyErr_SetObject(dataset_error, inst.ptr());
    }
  });

  m.def(
      "version", [] { return std::string(vlcloc::version()); }, "The C++ library's version, 'MAJOR.MINOR.PATCH'.");
  m.def("built_with_ceres", &vlcloc::built_with_ceres,
        "Whether vlcloc was built with Ceres (the refinement's CERES backend, the survey's fits).");
  m.attr("__version__") = std::string(vlcloc::version());
  m.attr("PI") = kPi;
  m.def("deg_to_rad", &deg_to_rad, py::arg("deg"), "Degrees -> radians.");
  m.def("rad_to_deg", &rad_to_deg, py::arg("rad"), "Radians -> degrees.");

  vlcloc::python::bind_camera(m);
  vlcloc::python::bind_pose(m);
  vlcloc::python::bind_conic(m);
  vlcloc::python::bind_attitude(m);
  vlcloc::python::bind_led_map(m);
  vlcloc::python::bind_observation(m);
  vlcloc::python::bind_motion(m);
  vlcloc::python::bind_solvers(m);
  vlcloc::python::bind_refinement(m);
  vlcloc::python::bind_crlb(m);
  vlcloc::python::bind_decoder(m);
  vlcloc::python::bind_simulator(m);
  vlcloc::python::bind_dataset(m);
  vlcloc::python::bind_localizer(m);
  vlcloc::python::bind_replay(m);
#ifdef VLCLOC_PYTHON_TIMING
  vlcloc::python::bind_timing(m);
#endif
  vlcloc::python::bind_media(m);
  vlcloc::python::bind_survey(m);
}
