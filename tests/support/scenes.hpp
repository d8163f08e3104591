// Random scenes for property tests: a camera below ceiling lamps, looking up, with
// every lamp inside the image. Observations come from the exact disk -> conic
// projection (conic.hpp), never from a solver's formulas.
#pragma once

#include <vlcloc/attitude.hpp>
#include <vlcloc/camera.hpp>
#include <vlcloc/conic.hpp>
#include <vlcloc/observation.hpp>
#include <vlcloc/pose.hpp>
#include <vlcloc/solvers/patent.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace vlcloc::testing {

inline Camera test_camera() {
  Camera cam;
  cam.width = 1920;
  cam.height = 1080;
  cam.K << 1400.0, 0.0, 959.5, 0.0, 1400.0, 539.5, 0.0, 0.0, 1.0;
  cam.line_time_s = 1.0 / (30.0 * 1125.0);
  return cam;
}

// Camera-to-map rotation of a camera looking up (optical axis along map +z when
// untilted), turned by `yaw` about z and tilted by `tilt` about the horizontal
// axis at angle `tilt_axis` from map x.
inline Eigen::Matrix3d upward_camera_rotation(double yaw, double tilt, double tilt_axis) {
  const Eigen::Vector3d axis(std::cos(tilt_axis), std::sin(tilt_axis), 0.0);
  return Eigen::AngleAxisd(tilt, axis).toRotationMatrix() * rot_z(yaw);
}

struct SceneOptions {
  double min_tilt_rad = 0.0, max_tilt_rad = deg_to_rad(30.0);
  double min_depth = 1.0, max_depth = 3.0;       // camera below the lamp plane
  double min_spacing = 0.5, max_spacing = 2.0;   // lamp to lamp
  double lamp_radius = 0.075;
  double lamp_z = 3.0;
  int lamps = 2;
  double margin_px = 20.0;                       // every lamp's ellipse this far inside
  // Tilt purely about the camera's x axis (pitch) or y axis (roll); default: any.
  enum class TiltKind { kAny, kPitchOnly, kRollOnly } tilt_kind = TiltKind::kAny;
};

struct Scene {
  Camera camera;
  Pose map_from_cam;
  std::vector<Eigen::Vector3d> lamp_positions;
  double lamp_radius = 0.0;
  std::vector<ImageConic> conics;  // exact image conics (ideal camera)
  std::vector<Ellipse> ellipses;
};

inline bool ellipse_inside(const Ellipse& e, const Camera& cam, double margin) {
  for (int k = 0; k < 16; ++k) {
    const Eigen::Vector2d p = e.point_at(2.0 * kPi * k / 16.0);
    if (p.x() < margin || p.y() < margin || p.x() > cam.width - 1 - margin || p.y() > cam.height - 1 - margin)
      return false;
  }
  return true;
}

// Draws scenes until every lamp is in view (the camera must see its lamps).
template <typename Rng>
Scene random_scene(Rng& rng, const SceneOptions& o = {}) {
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const auto lerp = [&](double a, double b) { return a + (b - a) * U(rng); };
  for (;;) {
    Scene s;
    s.camera = test_camera();
    s.lamp_radius = o.lamp_radius;
    const double yaw = lerp(-kPi, kPi);
    const double tilt = lerp(o.min_tilt_rad, o.max_tilt_rad);
    double axis = lerp(-kPi, kPi);
    // Camera x in the map is (cos yaw, sin yaw); pitch tilts about it, roll about y.
    if (o.tilt_kind == SceneOptions::TiltKind::kPitchOnly) axis = yaw + (U(rng) < 0.5 ? 0.0 : kPi);
    if (o.tilt_kind == SceneOptions::TiltKind::kRollOnly) axis = yaw + kPi / 2 + (U(rng) < 0.5 ? 0.0 : kPi);
    s.map_from_cam.R = upward_camera_rotation(yaw, tilt, axis);
    const double depth = lerp(o.min_depth, o.max_depth);
    s.map_from_cam.t = Eigen::Vector3d(lerp(-1.0, 1.0), lerp(-1.0, 1.0), o.lamp_z - depth);
    // First lamp: along a random ray inside the field of view.
    const Eigen::Vector2d px(lerp(0.15, 0.85) * s.camera.width, lerp(0.15, 0.85) * s.camera.height);
    const Eigen::Vector3d ray_c = (s.camera.K.inverse() * Eigen::Vector3d(px.x(), px.y(), 1.0));
    const Eigen::Vector3d ray_m = s.map_from_cam.R * ray_c;
    if (!(ray_m.z() > 0.1)) continue;
    const Eigen::Vector3d l0 = s.map_from_cam.t + ray_m * (depth / ray_m.z());
    s.lamp_positions.push_back(l0);
    for (int k = 1; k < o.lamps; ++k) {
      const double ang = lerp(-kPi, kPi), d = lerp(o.min_spacing, o.max_spacing);
      s.lamp_positions.push_back(l0 + Eigen::Vector3d(d * std::cos(ang), d * std::sin(ang), 0.0));
    }
    bool ok = true;
    for (const auto& L : s.lamp_positions) {
      const auto C = disk_image_conic(s.camera.K, s.map_from_cam, L, s.lamp_radius);
      if (!C) { ok = false; break; }
      const auto e = ellipse_from_conic(*C);
      // The lamp must be in front of the camera and fully inside the image.
      if (!e || !(s.map_from_cam.to_camera(L).z() > 0.0) || !ellipse_inside(*e, s.camera, o.margin_px)) {
        ok = false;
        break;
      }
      s.conics.push_back(*C);
      s.ellipses.push_back(*e);
    }
    if (ok) return s;
  }
}

// Points on the rim of a horizontal disk projected by an ideal pinhole camera:
// an independent construction of what the disk's image conic must contain.
inline std::vector<Eigen::Vector2d> sampled_rim_pixels(const Camera& cam, const Pose& map_from_cam,
                                                       const Eigen::Vector3d& center, double radius,
                                                       int n) {
  std::vector<Eigen::Vector2d> out;
  for (int k = 0; k < n; ++k) {
    const double th = 2.0 * kPi * k / n;
    const Eigen::Vector3d X = center + radius * Eigen::Vector3d(std::cos(th), std::sin(th), 0.0);
    const Eigen::Vector3d Xc = map_from_cam.to_camera(X);
    out.push_back((cam.K * (Xc / Xc.z())).head<2>());
  }
  return out;
}

inline double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(pos);
  const double f = pos - i;
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

// The patent solver's input for the first two lamps of a scene: exact ellipses,
// the patent's angles from the true attitude (screen camera mounting).
inline PatentProblem patent_problem_of(const Scene& s, double map_north_rad) {
  PatentProblem p;
  p.focal_px = s.camera.fx();
  p.principal_point_px = s.camera.principal_point();
  p.lamp_radius_m = s.lamp_radius;
  p.map_north_rad = map_north_rad;
  p.angles = patent_angles_from_attitude(enu_from_map(map_north_rad) * s.map_from_cam.R);
  for (int k = 0; k < 2; ++k) p.lamps[k] = {s.ellipses[k].center_px, s.ellipses[k].semi_major_px, s.lamp_positions[k]};
  return p;
}

// Rotation angle between two rotations, accurate near zero (atan2 on the quaternion).
inline double rotation_error_rad(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
  return Eigen::AngleAxisd(Eigen::Quaterniond(A.transpose() * B).normalized()).angle();
}

// The scene's lamps as solver input: exact conics, no rim points.
inline std::vector<LampObservation> exact_observations(const Scene& s) {
  std::vector<LampObservation> obs;
  for (std::size_t k = 0; k < s.conics.size(); ++k) obs.push_back({s.conics[k], s.lamp_positions[k], s.lamp_radius, {}});
  return obs;
}

// The test camera with noticeable barrel distortion, to check that distortion is handled consistently.
inline Camera distorted_camera() {
  Camera c = test_camera();
  c.distortion << -0.12, 0.05, 0.0008, -0.0005, 0.0, 0.0, 0.0, 0.0;
  return c;
}

}  // namespace vlcloc::testing
