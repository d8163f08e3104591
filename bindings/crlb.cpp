// Python bindings of include/vlcloc/crlb.hpp: the Cramer-Rao bound.
#include "bind.hpp"

#include <vlcloc/crlb.hpp>
#include <vlcloc/refinement.hpp>
#include <vlcloc/solvers/centres.hpp>
#include <vlcloc/solvers/exact.hpp>
#include <vlcloc/solvers/p3p.hpp>
#include <vlcloc/solvers/patent.hpp>
#include <vlcloc/solvers/pnp.hpp>
#include <vlcloc/solvers/up2p.hpp>

namespace vlcloc::python {

void bind_crlb(py::module_& m) {
  // ---- CRLB -------------------------------------------------------------------------------
  py::class_<CrlbResult>(m, "CrlbResult", "Cramer-Rao bound on the pose.")
      .def_readonly("reason", &CrlbResult::reason)
      .def_readonly("why", &CrlbResult::why)
      .def_property_readonly("ok", &CrlbResult::ok)
      .def_readonly("fisher_information", &CrlbResult::fisher_information)
      .def_readonly("covariance_bound", &CrlbResult::covariance_bound)
      .def_readonly("position_sigma_bound_m", &CrlbResult::position_sigma_bound_m)
      .def_readonly("position_rmse_bound_m", &CrlbResult::position_rmse_bound_m)
      .def_readonly("rotation_rmse_bound_rad", &CrlbResult::rotation_rmse_bound_rad)
      .def("__repr__", [](const CrlbResult& c) {
        std::ostringstream os;
        os << "CrlbResult(ok=" << (c.ok() ? "True" : "False") << ", position_rmse_bound_m=" << c.position_rmse_bound_m
           << ", rotation_rmse_bound_rad=" << c.rotation_rmse_bound_rad << ")";
        return os.str();
      });
  m.def(
      "pose_crlb",
      [](const Camera& cam, const py::object& lamp_positions, double lamp_radius, const Pose& truth,
         int rim_points_per_lamp, double rim_sigma_px, const std::optional<AttitudeMeasurement>& prior) {
        const auto pos = numpy_to_points3(lamp_positions);
        return pose_crlb(cam, pos, lamp_radius, truth, rim_points_per_lamp, rim_sigma_px, prior ? &*prior : nullptr);
      },
      py::arg("camera"), py::arg("lamp_positions"), py::arg("lamp_radius_m"), py::arg("truth"),
      py::arg("rim_points_per_lamp"), py::arg("rim_sigma_px"), py::arg("prior") = py::none(),
      "Cramer-Rao bound for rim points at equal angles on each lamp (lamp_positions N x 3).");
}

}  // namespace vlcloc::python
