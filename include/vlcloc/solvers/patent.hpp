// The closed-form two-LED + angle-sensor solver of patent CN111812585B, implemented
// as the text states it (docs/patent-solver.md, shared/spec/patent-algorithm.md).
//
// It is approximate by construction: it treats each ellipse's semi-major axis as
// the image of an unforeshortened lamp diameter and the ellipse centre as the image
// of the lamp centre, and it chooses between two mirror solutions with a heuristic
// on ROLL. solve_two_lamp_exact (solvers/exact.hpp) is the exact replacement; this
// one is kept faithful so that every gain is measured against it.
#pragma once

#include <vlcloc/attitude.hpp>
#include <vlcloc/common.hpp>
#include <vlcloc/conic.hpp>
#include <vlcloc/observation.hpp>

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <string>

namespace vlcloc {

// One lamp as the patent's step S1 delivers it.
struct PatentLampObservation {
  Eigen::Vector2d ellipse_center_px = Eigen::Vector2d::Zero();  // absolute pixel (undistorted)
  double semi_major_px = 0.0;                                    // a
  Eigen::Vector3d lamp_position_m = Eigen::Vector3d::Zero();     // (x, y, z) in the map
};

struct PatentProblem {
  std::array<PatentLampObservation, 2> lamps;
  double lamp_radius_m = 0.0;                                // r, metres
  double focal_px = 0.0;                                     // f
  Eigen::Vector2d principal_point_px = Eigen::Vector2d::Zero();  // the patent's "image centre"
  PatentAngles angles;                                       // t, AZIMUTH, ROLL
  double map_north_rad = 0.0;                                // angle 3
};

// S2.3 says to take "the absolute differences of the four values two by two"; it
// does not say whether two values of the same lamp may pair.
enum class PatentZPairing {
  kAllPairs,    // all six pairs of {Z1..Z4}: the text read literally
  kCrossLamps,  // only the four pairs (one of lamp 1, one of lamp 2)
};

// Which ROLL S3.5's left/right rule reads. The patent gives ROLL in [-90, 90]
// degrees, the range of Android's legacy orientation sensor (TYPE_ORIENTATION),
// whose roll is positive "when the x-axis moves toward the z-axis", i.e. the
// negative of SensorManager.getOrientation's roll (PatentAngles::roll_rad). Read
// that way the rule picks the camera on the side away from which it leans, which
// is right whenever the camera leans towards the lamps it sees; read with
// getOrientation's sign it picks the mirror point in those same scenes.
enum class PatentRollConvention {
  kLegacyOrientationSensor,  // ROLL = -getOrientation roll (the reading that works)
  kGetOrientation,           // ROLL = getOrientation roll, taken literally
};

struct PatentOptions {
  PatentZPairing z_pairing = PatentZPairing::kAllPairs;
  PatentRollConvention roll_convention = PatentRollConvention::kLegacyOrientationSensor;
  // When the two circles of S3.2 miss each other (noise), use the point on the
  // line of centres between them instead of failing. Off: the text has no such step.
  bool snap_when_circles_miss = false;
};

struct PatentSolution {
  Reason reason = Reason::kInvalidInput;
  // The failure in one sentence, or on success the side rule's pick (S3.5): "left point"
  // (the intersection left of vector 1, lamp 2 -> lamp 1) or "right point".
  std::string why;

  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // camera optical centre, map frame

  // Intermediates, in the patent's names with their units.
  std::array<double, 4> h_px{};            // h11, h12, h21, h22
  std::array<double, 4> z_candidates_m{};  // Z1..Z4, below the lamp plane
  std::array<int, 2> chosen_pair{{-1, -1}};
  double Z_m = 0.0;                         // depth of the camera below the lamp plane
  std::array<double, 2> circle_radius_m{};  // horizontal distance to lamp 1 and lamp 2
  std::array<Eigen::Vector2d, 2> intersections{{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()}};
  bool circles_missed = false;
  int left_index = -1;                  // which intersection lies left of vector 1
  int picked = -1;                      // which intersection is the camera
  double angle4_rad = 0.0;              // bearing of vector 1 from north
  double azimuth_minus_angle4_rad = 0.0;

  bool ok() const noexcept { return reason == Reason::kOk; }
};

namespace detail {

// The solver's steps, writing into the caller's solution: every exit leaves `s` in
// place, so the public function returns one named object (no copy of the result and
// its message; the message was copied once more on every failure).
inline void solve_two_led_patent_into(const PatentProblem& p, const PatentOptions& opt, PatentSolution& s) noexcept {
  const auto fail = [&s](Reason r, const char* why) {
    s.reason = r;
    s.why = why;
    s.position_m.setZero();
  };
  const double f = p.focal_px, r = p.lamp_radius_m, t = p.angles.tilt_rad;
  if (!is_finite(f) || !(f > 0.0)) return fail(Reason::kInvalidInput, "focal length must be > 0");
  if (!is_finite(r) || !(r > 0.0)) return fail(Reason::kInvalidInput, "lamp radius must be > 0");
  if (!is_finite(p.principal_point_px) || !is_finite(p.map_north_rad) || !is_finite(t) ||
      !is_finite(p.angles.azimuth_rad) || !is_finite(p.angles.roll_rad))
    return fail(Reason::kInvalidInput, "an angle or the principal point is not finite");
  if (!(t >= 0.0) || !(t < kPi / 2.0)) return fail(Reason::kInvalidInput, "tilt must be in [0, 90) degrees");
  for (const auto& l : p.lamps) {
    if (!is_finite(l.ellipse_center_px) || !is_finite(l.lamp_position_m) || !is_finite(l.semi_major_px))
      return fail(Reason::kInvalidInput, "a lamp observation is not finite");
    if (!(l.semi_major_px > 0.0)) return fail(Reason::kInvalidInput, "semi-major axis must be > 0");
  }
  const Eigen::Vector2d v1 = (p.lamps[0].lamp_position_m - p.lamps[1].lamp_position_m).head<2>();
  if (!(v1.norm() > 1e-9)) return fail(Reason::kDegenerateGeometry, "the two lamps are at one position");

  // S2.2: h = (f -+ d tan t) cos t, the height of the image point at distance d from
  // the image centre on the raised (-) or lowered (+) side of the tilted image plane.
  std::array<Eigen::Vector2d, 2> ij;
  std::array<double, 2> a{};
  for (int k = 0; k < 2; ++k) {
    ij[k] = p.lamps[k].ellipse_center_px - p.principal_point_px;
    a[k] = p.lamps[k].semi_major_px;
    const double d = ij[k].norm();
    s.h_px[2 * k] = (f - d * std::tan(t)) * std::cos(t);
    s.h_px[2 * k + 1] = (f + d * std::tan(t)) * std::cos(t);
  }
  // S2.3: similar triangles Z / h = r / a.
  for (int m = 0; m < 4; ++m) s.z_candidates_m[m] = s.h_px[m] * r / a[m / 2];
  // Huge finite inputs overflow here; no pair would then be chosen below.
  for (const double z : s.z_candidates_m)
    if (!is_finite(z)) return fail(Reason::kInvalidInput, "a height candidate overflowed (input out of range)");
  double best = INFINITY;
  for (int m = 0; m < 4; ++m)
    for (int n = m + 1; n < 4; ++n) {
      if (opt.z_pairing == PatentZPairing::kCrossLamps && m / 2 == n / 2) continue;
      const double diff = std::abs(s.z_candidates_m[m] - s.z_candidates_m[n]);
      if (diff < best) {
        best = diff;
        s.chosen_pair = {m, n};
      }
    }
  s.Z_m = 0.5 * (s.z_candidates_m[s.chosen_pair[0]] + s.z_candidates_m[s.chosen_pair[1]]);
  if (!(s.Z_m > 0.0)) return fail(Reason::kDegenerateGeometry, "height Z is not positive");

  // S3.1: r / |camera - lamp| = a / sqrt(f^2 + i^2 + j^2), so the horizontal distance
  // to each lamp is sqrt(range^2 - Z^2): two circles about the lamps.
  for (int k = 0; k < 2; ++k) {
    const double range = r * std::sqrt(f * f + ij[k].squaredNorm()) / a[k];
    const double rho2 = range * range - s.Z_m * s.Z_m;
    if (!(rho2 >= 0.0)) return fail(Reason::kNoIntersection, "a lamp's range is shorter than Z");
    s.circle_radius_m[k] = std::sqrt(rho2);
  }
  // S3.2: intersect the two circles.
  const Eigen::Vector2d c1 = p.lamps[0].lamp_position_m.head<2>(), c2 = p.lamps[1].lamp_position_m.head<2>();
  const Eigen::Vector2d c21 = c2 - c1;
  const double D = c21.norm(), r1 = s.circle_radius_m[0], r2 = s.circle_radius_m[1];
  const Eigen::Vector2d u = c21 / D, n(-u.y(), u.x());
  double along = (D * D + r1 * r1 - r2 * r2) / (2.0 * D);
  double across2 = r1 * r1 - along * along;
  if (across2 < 0.0) {
    if (!opt.snap_when_circles_miss) return fail(Reason::kNoIntersection, "the two circles do not meet");
    s.circles_missed = true;
    across2 = 0.0;
    // Midpoint of the circles' closest approach, on the line of centres.
    if (D > r1 + r2) along = 0.5 * (r1 + D - r2);          // apart
    else if (r1 > r2) along = 0.5 * (r1 + D + r2);         // circle 2 inside circle 1
    else along = 0.5 * (-r1 + D - r2);                     // circle 1 inside circle 2
  }
  const double across = std::sqrt(across2);
  s.intersections[0] = c1 + along * u + across * n;
  s.intersections[1] = c1 + along * u - across * n;

  // S3.3: vector 1 points from lamp 2 to lamp 1; rotate by -angle0 so it lies on +X,
  // then the point with the larger Y is on its left.
  const double angle0 = std::atan2(v1.y(), v1.x());
  const auto rotated_y = [angle0](const Eigen::Vector2d& q) {
    return -std::sin(angle0) * q.x() + std::cos(angle0) * q.y();
  };
  s.left_index = rotated_y(s.intersections[0]) > rotated_y(s.intersections[1]) ? 0 : 1;

  // S3.4: angle 1 = vector 1 from the map's +Y (eastward positive), angle 3 = map
  // north, so angle 4 (vector 1 from north) = angle 1 + angle 3; angle 2 = AZIMUTH.
  const double angle1 = std::atan2(v1.x(), v1.y());
  s.angle4_rad = wrap_2pi(angle1 + p.map_north_rad);
  s.azimuth_minus_angle4_rad = wrap_2pi(s.angle4_rad - p.angles.azimuth_rad);
  if (s.circles_missed) {
    s.picked = 0;
    s.why = "circles missed; took their closest approach";
  } else {
    // S3.5: ROLL > 0: |angle 4 - angle 2| in (90, 270) degrees -> left point, else
    // right; ROLL < 0: the reverse. ROLL = 0 is not covered by the text.
    const double roll = opt.roll_convention == PatentRollConvention::kLegacyOrientationSensor
                            ? -p.angles.roll_rad
                            : p.angles.roll_rad;
    if (roll == 0.0) return fail(Reason::kAmbiguous, "ROLL = 0: the patent's side rule cannot decide");
    const double dd = s.azimuth_minus_angle4_rad;
    const bool behind = dd > kPi / 2.0 && dd < 1.5 * kPi;
    const bool left = (roll > 0.0) ? behind : !behind;
    s.picked = left ? s.left_index : 1 - s.left_index;
    // S3.5's own words; at most 15 characters, so the message sits in std::string's
    // inline buffer and a solve that succeeds does not allocate.
    s.why = left ? "left point" : "right point";
  }
  const double z_plane = 0.5 * (p.lamps[0].lamp_position_m.z() + p.lamps[1].lamp_position_m.z());
  s.position_m = Eigen::Vector3d(s.intersections[s.picked].x(), s.intersections[s.picked].y(), z_plane - s.Z_m);
  if (!is_finite(s.position_m)) return fail(Reason::kDegenerateGeometry, "non-finite position");
  s.reason = Reason::kOk;
}

}  // namespace detail

inline PatentSolution solve_two_led_patent(const PatentProblem& p, const PatentOptions& opt = {}) noexcept {
  PatentSolution s;
  detail::solve_two_led_patent_into(p, opt, s);
  return s;
}

// The patent's solver with the exact solvers' arguments: two lamps' undistorted conics,
// the sensor's attitude and the map's north (the patent's angles are the sensor's, read
// against east-north-up). What S1 hands the patent is built here: each conic's ellipse
// centre and semi-major axis, one lamp radius (the two lamps' mean) and t, AZIMUTH, ROLL.
inline PatentSolution solve_two_led_patent(const Eigen::Matrix3d& K, Span<const LampObservation> lamps,
                                           const AttitudeMeasurement& att, double map_north_rad,
                                           const PatentOptions& opt = {}) noexcept {
  PatentSolution s;
  if (lamps.size() != 2 || !is_finite(K) || !is_finite(att.R_map_cam) || !is_finite(map_north_rad)) {
    s.why = lamps.size() != 2 ? "the patent takes two lamps" : "camera, attitude or map north not finite";
    return s;
  }
  PatentProblem p;
  p.focal_px = 0.5 * (K(0, 0) + K(1, 1));
  p.principal_point_px = Eigen::Vector2d(K(0, 2), K(1, 2));
  p.map_north_rad = map_north_rad;
  p.angles = patent_angles_from_attitude(enu_from_map(map_north_rad) * att.R_map_cam);
  for (int k = 0; k < 2; ++k) {
    const std::optional<Ellipse> e = ellipse_from_conic(lamps[k].conic);
    if (!e) {
      s.reason = Reason::kDegenerateGeometry;
      s.why = "a lamp's conic is not an ellipse";
      return s;
    }
    p.lamps[k] = {e->center_px, e->semi_major_px, lamps[k].lamp_position_m};
    p.lamp_radius_m += 0.5 * lamps[k].lamp_radius_m;
  }
  return solve_two_led_patent(p, opt);
}

}  // namespace vlcloc
