// The refinement's API when vlcloc is built without Ceres: it reports
// Reason::kUnavailable, so callers need no #ifdef. With Ceres, vlcloc::refine
// (src/refinement.cpp) defines these functions instead.
#include <vlcloc/refinement.hpp>

#ifndef VLCLOC_HAVE_CERES
namespace vlcloc {

bool refinement_available() noexcept { return false; }

RefinementResult refine_pose(const Camera& /*camera*/, const std::vector<LampObservation>& /*lamps*/,
                             const Pose& start, const AttitudeMeasurement* /*attitude*/,
                             const RefinementOptions& /*options*/) {
  RefinementResult r;
  r.reason = Reason::kUnavailable;
  r.why = "vlcloc was built without Ceres (VLCLOC_WITH_CERES=OFF or Ceres not found)";
  r.map_from_cam = is_finite(start.R) && is_finite(start.t) ? start : Pose{};
  return r;
}

RefinementResult refine_pose(const Camera& camera, const std::vector<LampObservation>& lamps, const Pose& start,
                             const AttitudeMeasurement* attitude, const ReadoutMotion* /*motion*/,
                             const RefinementOptions& options) {
  return refine_pose(camera, lamps, start, attitude, options);
}

bool refinement_residuals(const Camera& /*camera*/, const std::vector<LampObservation>& /*lamps*/,
                          const Pose& /*pose*/, const AttitudeMeasurement* /*attitude*/,
                          const ReadoutMotion* /*motion*/, const RefinementOptions& /*options*/,
                          Eigen::VectorXd* /*residuals*/, Eigen::Matrix<double, Eigen::Dynamic, 6>* /*jacobian*/) {
  return false;
}

bool refinement_residuals(const Camera& /*camera*/, const std::vector<LampObservation>& /*lamps*/,
                          const Pose& /*pose*/, const AttitudeMeasurement* /*attitude*/,
                          const RefinementOptions& /*options*/, Eigen::VectorXd* /*residuals*/,
                          Eigen::Matrix<double, Eigen::Dynamic, 6>* /*jacobian*/) {
  return false;
}

}  // namespace vlcloc
#endif
