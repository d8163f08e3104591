// Shared vocabulary: the reasons a per-frame computation can fail, and the
// finite-number checks every public function runs on its inputs.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <string_view>

namespace vlcloc {

// Why a per-frame result carries no value. Per-frame outcomes are values, not
// exceptions: a robot's loop should never need a try/catch to survive a frame.
enum class Reason {
  kOk = 0,
  kInvalidInput,        // NaN/Inf, non-positive radius or focal length, ...
  kDegenerateGeometry,  // lamps coincide, conic is not an ellipse, camera in the lamp plane
  kNoIntersection,      // the patent's two circles do not meet
  kAmbiguous,           // a decision the method cannot make (e.g. the patent with ROLL = 0)
  kNotEnoughLamps,      // fewer lamps in view than the method needs
  kNoAttitude,          // the method needs gravity/compass and none was given
  kNoLamp,              // no lamp found in the frame
  kUnknownLamp,         // lamps found but none matched the map
  kOutlier,             // the solution failed a consistency check
  kNotConverged,        // an iterative method did not converge
  kUnavailable,         // the component was not built (e.g. no Ceres)
  kRejected,            // a refinement that did not improve the start was rejected
};

constexpr std::string_view to_string(Reason r) noexcept {
  switch (r) {
    case Reason::kOk: return "ok";
    case Reason::kInvalidInput: return "invalid input";
    case Reason::kDegenerateGeometry: return "degenerate geometry";
    case Reason::kNoIntersection: return "no intersection";
    case Reason::kAmbiguous: return "ambiguous";
    case Reason::kNotEnoughLamps: return "not enough lamps";
    case Reason::kNoAttitude: return "no attitude";
    case Reason::kNoLamp: return "no lamp in view";
    case Reason::kUnknownLamp: return "unknown lamp";
    case Reason::kOutlier: return "outlier";
    case Reason::kNotConverged: return "not converged";
    case Reason::kUnavailable: return "unavailable";
    case Reason::kRejected: return "rejected";
  }
  return "unknown reason";
}

inline bool is_finite(double v) noexcept { return std::isfinite(v); }

template <typename Derived>
bool is_finite(const Eigen::MatrixBase<Derived>& m) noexcept {
  // allFinite() is false for any NaN or Inf entry.
  return m.allFinite();
}

constexpr double kPi = 3.14159265358979323846;
constexpr double deg_to_rad(double deg) noexcept { return deg * kPi / 180.0; }
constexpr double rad_to_deg(double rad) noexcept { return rad * 180.0 / kPi; }

}  // namespace vlcloc
