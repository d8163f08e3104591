// Python bindings of include/vlcloc/refinement.hpp: the rim-point refinement.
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

void bind_refinement(py::module_& m) {
  // ---- Refinement ----------------------------------------------------------------------
  py::enum_<RefinementBackend>(m, "RefinementBackend", "Which solver minimises the refinement's objective.")
      .value("DENSE", RefinementBackend::kDense, "Hand-written Levenberg-Marquardt, analytic Jacobians (default).")
      .value("CERES", RefinementBackend::kCeres,
             "ceres::Solve on the same residuals (reference); only when built with Ceres, else the result is "
             "UNAVAILABLE.");
  auto ropt = py::class_<RefinementOptions>(m, "RefinementOptions", "Options of refine_pose.");
  def_kwargs_init<RefinementOptions>(ropt);
  ropt.def_readwrite("backend", &RefinementOptions::backend)
      .def_readwrite("rim_sigma_px", &RefinementOptions::rim_sigma_px)
      .def_readwrite("huber_px", &RefinementOptions::huber_px)
      .def_readwrite("max_iterations", &RefinementOptions::max_iterations)
      .def_readwrite("function_tolerance", &RefinementOptions::function_tolerance,
                     "Stop when a step lowers the cost by less than this fraction of it.")
      .def_readwrite("parameter_tolerance", &RefinementOptions::parameter_tolerance,
                     "Stop when the step is shorter than this times (|t| + this).")
      .def_readwrite("estimate_covariance", &RefinementOptions::estimate_covariance)
      .def_readwrite("prior_bound_probability", &RefinementOptions::prior_bound_probability,
                     "Rate at which correct refinements are rejected by the chi-square test of the refined "
                     "attitude against the sensor (sensor error as stated).")
      .def_readwrite("use_yaw_prior", &RefinementOptions::use_yaw_prior)
      .def_readwrite("closed_form_start", &RefinementOptions::closed_form_start)
      .def_readwrite("max_rms_px", &RefinementOptions::max_rms_px)
      .def_readwrite("min_rim_points_per_lamp", &RefinementOptions::min_rim_points_per_lamp)
      .def_readwrite("center_sigma_px", &RefinementOptions::center_sigma_px,
                     "1 sigma of a centre-only lamp's measured centre, per axis, raw pixels.")
      .def_readwrite("fit_velocity", &RefinementOptions::fit_velocity,
                     "With a motion whose fit_velocity is set: the velocity is fitted with the pose (dense backend).");

  py::class_<RefinementResult>(m, "RefinementResult", "Result of refine_pose.")
      .def_readonly("reason", &RefinementResult::reason)
      .def_readonly("why", &RefinementResult::why)
      .def_property_readonly("ok", &RefinementResult::ok, "reason == Reason.OK")
      .def_readonly("map_from_cam", &RefinementResult::map_from_cam)
      .def_readonly("covariance", &RefinementResult::covariance,
                    "6x6 over (x, y, z, rot x, rot y, rot z), map frame, rotation on the left.")
      .def_readonly("has_covariance", &RefinementResult::has_covariance)
      .def_readonly("initial_cost", &RefinementResult::initial_cost)
      .def_readonly("final_cost", &RefinementResult::final_cost)
      .def_readonly("iterations", &RefinementResult::iterations)
      .def_readonly("rms_px", &RefinementResult::rms_px)
      .def_readonly("rim_points_used", &RefinementResult::rim_points_used)
      .def_readonly("centres_used", &RefinementResult::centres_used, "Centre-only lamps (a point residual each).")
      .def_readonly("velocity_fitted", &RefinementResult::velocity_fitted)
      .def_readonly("velocity_mps", &RefinementResult::velocity_mps,
                    "The velocity within the frame, map frame: fitted, or the motion's.")
      .def_readonly("velocity_covariance", &RefinementResult::velocity_covariance, "3x3, (m/s)^2.")
      .def_property_readonly("ok", [](const RefinementResult& r) { return r.reason == Reason::kOk; })
      .def("__repr__", [](const RefinementResult& r) {
        std::ostringstream os;
        os << "RefinementResult(" << reason_name(r.reason) << ", t=" << fmt_vec(r.map_from_cam.t)
           << ", rms_px=" << r.rms_px << ", iterations=" << r.iterations;
        if (!r.why.empty()) os << ", why='" << r.why << "'";
        os << ")";
        return os.str();
      });
  m.def("refinement_backend_available", &refinement_backend_available, py::arg("backend"),
        "Whether refine_pose can use this backend: DENSE always, CERES when vlcloc was built with Ceres.");
  m.def(
      "refine_pose",
      [](const Camera& cam, const py::sequence& lamps, const Pose& start, const std::optional<AttitudeMeasurement>& att,
         const RefinementOptions& o, const std::optional<ReadoutMotion>& motion) {
        const auto v = observations_from(lamps);
        py::gil_scoped_release release;
        return refine_pose(cam, v, start, att ? &*att : nullptr, motion ? &*motion : nullptr, o);
      },
      py::arg("camera"), py::arg("lamps"), py::arg("start"), py::arg("attitude") = py::none(),
      py::arg("options") = RefinementOptions{}, py::arg("motion") = py::none(),
      "Maximum-likelihood refinement over the lamps' rim points with the angle sensor as a prior "
      "(attitude=None: no prior). motion: a ReadoutMotion (each rim point fitted with the pose at its "
      "line's time; the result is the pose at the frame's timestamp) or None. Releases the GIL.");
}

}  // namespace vlcloc::python
