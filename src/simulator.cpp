// Rolling-shutter renderer (include/vlcloc/simulator.hpp, docs/simulator.md).
#include <vlcloc/simulator.hpp>

#include "lamp_optics_raster.hpp"
#include "pwm_on_time.hpp"
#include "render_raster.hpp"
#include "render_sensor.hpp"
#include "splitmix64.hpp"

#include <vlcloc/conic_fit.hpp>

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>

namespace vlcloc {
namespace {

using detail::Box;
using detail::clip_box;
using detail::coverage;
using detail::coverage_per_line;
using detail::gaussian_blur;
using detail::pwm_on_time;
using detail::SourceRaster;
using detail::splitmix64;

void check(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("render_frame: " + what);
}

// ---- Real optics (lamp_optics.hpp) ---------------------------------------------------
void check_optics(const RenderOptions& o) {
  const LampRadiance& r = o.radiance;
  check(is_finite(r.centre_gain) && r.centre_gain >= 0.0, "radiance.centre_gain must be >= 0");
  check(is_finite(r.centre_width) && r.centre_width > 0.0, "radiance.centre_width must be > 0");
  check(is_finite(r.ring_gain) && r.ring_gain >= 0.0, "radiance.ring_gain must be >= 0");
  check(is_finite(r.ring_radius) && r.ring_radius > 0.0 && r.ring_radius <= 1.0,
        "radiance.ring_radius must be in (0, 1]");
  check(is_finite(r.ring_width) && r.ring_width > 0.0, "radiance.ring_width must be > 0");
  check(is_finite(r.edge_level) && r.edge_level >= 0.0 && r.edge_level <= 1.0, "radiance.edge_level must be in [0, 1]");
  check(is_finite(r.unevenness) && r.unevenness >= 0.0 && r.unevenness < 1.0, "radiance.unevenness must be in [0, 1)");
  const GlarePsf& g = o.glare;
  check(is_finite(g.halo_fraction) && g.halo_fraction >= 0.0 && g.halo_fraction < 1.0,
        "glare.halo_fraction must be in [0, 1)");
  check(is_finite(g.halo_width_px) && g.halo_width_px > 0.0 && g.halo_width_px <= 200.0,
        "glare.halo_width_px must be in (0, 200]");
  check(is_finite(g.halo_beta) && g.halo_beta > 1.0 && g.halo_beta <= 10.0, "glare.halo_beta must be in (1, 10]");
  const CameraResponse& c = o.response;
  check(is_finite(c.vignetting_loss) && c.vignetting_loss >= 0.0 && c.vignetting_loss < 1.0,
        "response.vignetting_loss must be in [0, 1)");
  check(is_finite(c.gamma) && c.gamma >= 1.0 && c.gamma <= 4.0, "response.gamma must be in [1, 4]");
  check(is_finite(c.lamp_colour_bgr) && c.lamp_colour_bgr.minCoeff() >= 0.0, "response.lamp_colour_bgr must be >= 0");
  check(is_finite(c.ambient_colour_bgr) && c.ambient_colour_bgr.minCoeff() >= 0.0,
        "response.ambient_colour_bgr must be >= 0");
}

// Angle of lamp i's unevenness: its own stream of (phase_seed, index), apart from
// the PWM phase's, so that turning the unevenness on changes no phase.
double radiance_angle(std::uint64_t phase_seed, std::size_t i) {
  std::mt19937_64 rng(splitmix64(phase_seed ^ splitmix64(i + 1) ^ 0x6C616D7052616469ull));
  return std::uniform_real_distribution<double>(-kPi, kPi)(rng);
}

// The pose of a moving camera at readout line `line` (continuous), checked finite.
Pose pose_at_line(const PoseAtReadoutTime& motion, const Camera& cam, double line) {
  const Pose p = motion(line * cam.line_time_s);
  check(is_finite(p.R) && is_finite(p.t),
        "pose at readout time " + std::to_string(line * cam.line_time_s) + " s has NaN/Inf entries");
  return p;
}

// The readout line at which a moving camera sees the map point X: the fixed point of
// line = line_of(project(pose(line), X)), by iteration from line 0. It contracts when
// the image moves by much less than a line per line time (2 deg of turn per line
// time), i.e. for any camera a person or a robot carries. nullopt when X is not in
// front of the camera at some step.
std::optional<double> line_seeing(const PoseAtReadoutTime& motion, const Camera& cam, const Eigen::Vector3d& X,
                                  double r2_valid) {
  double line = 0.0;
  for (int it = 0; it < 6; ++it) {
    const Eigen::Vector3d Xc = pose_at_line(motion, cam, line).to_camera(X);
    if (!(Xc.z() > 1e-6) || (Xc.head<2>() / Xc.z()).squaredNorm() > r2_valid) return std::nullopt;
    const auto px = project(cam, Xc);
    if (!px) return std::nullopt;
    const double next = cam.readout == Readout::kRows ? px->y() : px->x();
    if (std::abs(next - line) < 1e-6) return next;
    line = next;
  }
  return line;
}

// ---- Inputs ------------------------------------------------------------------------
void check_render_inputs(const Camera& cam, const LedMap& leds, const Pose& map_from_cam, double frame_time_s,
                         const RenderOptions& o) {
  if (const auto e = validate(cam)) throw std::invalid_argument("render_frame: camera: " + std::string(*e));
  check(is_finite(map_from_cam.R) && is_finite(map_from_cam.t), "pose has NaN/Inf entries");
  check(is_finite(frame_time_s), "frame_time_s is not finite");
  check(o.bit_depth == 8 || o.bit_depth == 16, "bit_depth must be 8 or 16");
  check(o.channels == 1 || o.channels == 3, "channels must be 1 or 3");
  check(o.supersample >= 1 && o.supersample <= 32, "supersample must be in [1, 32]");
  check(is_finite(o.exposure_s) && o.exposure_s >= 0.0, "exposure_s must be >= 0");
  check(is_finite(o.lamp_brightness) && o.lamp_brightness >= 0.0, "lamp_brightness must be >= 0");
  check(is_finite(o.ambient) && o.ambient >= 0.0, "ambient must be >= 0");
  check(is_finite(o.blur_sigma_px) && o.blur_sigma_px >= 0.0 && o.blur_sigma_px <= 50.0,
        "blur_sigma_px must be in [0, 50]");
  check(is_finite(o.isp_blur_sigma_px) && o.isp_blur_sigma_px >= 0.0 && o.isp_blur_sigma_px <= 50.0,
        "isp_blur_sigma_px must be in [0, 50]");
  check(is_finite(o.read_noise) && o.read_noise >= 0.0, "read_noise must be >= 0");
  check(is_finite(o.full_well_electrons) && o.full_well_electrons >= 0.0, "full_well_electrons must be >= 0");
  check(is_finite(o.gain) && o.gain >= 0.0, "gain must be >= 0");
  check_optics(o);
  check(is_finite(leds.map_north_rad), "map_north is not finite");
  for (std::size_t i = 0; i < leds.lamps.size(); ++i) {
    const Lamp& l = leds.lamps[i];
    const std::string where = "leds[" + std::to_string(i) + "]: ";
    check(is_finite(l.position_m), where + "position is not finite");
    check(is_finite(l.radius_m) && l.radius_m > 0.0, where + "radius must be > 0");
    check(is_finite(l.frequency_hz) && l.frequency_hz > 0.0, where + "frequency_hz must be > 0");
    check(is_finite(l.duty_cycle) && l.duty_cycle >= 0.0 && l.duty_cycle <= 1.0,
          where + "duty_cycle must be in [0, 1]");
  }
  for (std::size_t i = 0; i < o.distractors.size(); ++i) {
    const Distractor& d = o.distractors[i];
    const std::string where = "distractors[" + std::to_string(i) + "]: ";
    check(is_finite(d.position_m) && is_finite(d.size_m) && is_finite(d.yaw_rad), where + "not finite");
    check(is_finite(d.brightness) && d.brightness >= 0.0, where + "brightness must be >= 0");
    check(is_finite(d.blur_sigma_px) && d.blur_sigma_px >= 0.0 && d.blur_sigma_px <= 50.0,
          where + "blur_sigma_px must be in [0, 50]");
    if (d.kind == Distractor::Kind::kWindow)
      check(d.size_m.x() > 0.0 && d.size_m.y() > 0.0, where + "size_m must be > 0");
    else
      check(is_finite(d.radius_m) && d.radius_m > 0.0, where + "radius_m must be > 0");
    if (d.kind == Distractor::Kind::kReflection)
      check(d.source_lamp < leds.lamps.size(), where + "source_lamp is not a lamp of the map");
  }
}

// Per-lamp PWM phase at line 0: f * t0 + a free-running offset from (phase_seed, index).
std::vector<double> pwm_phases(const LedMap& leds, double frame_time_s, std::uint64_t phase_seed) {
  std::vector<double> phase(leds.lamps.size());
  for (std::size_t i = 0; i < leds.lamps.size(); ++i) {
    std::mt19937_64 rng(splitmix64(phase_seed ^ splitmix64(i + 1)));
    const double offset = std::uniform_real_distribution<double>(0.0, 1.0)(rng);
    // Reduce f * t0 modulo 1 in two parts to keep precision for long recordings.
    const double f = leds.lamps[i].frequency_hz;
    const double whole = std::floor(frame_time_s);
    const double c = std::fmod(f * whole, 1.0) + f * (frame_time_s - whole) + offset;
    phase[i] = c - std::floor(c);
  }
  return phase;
}

// ---- One frame's sources -------------------------------------------------------------
// What every source of one frame shares, and the light they add up to: one lazily
// allocated row per image row that any source touches (most of a frame is ambient only).
struct FrameRaster {
  const Camera& cam;
  const LedMap& leds;
  const Pose& map_from_cam;         // the pose of every line, or of line 0 when moving
  const PoseAtReadoutTime* motion;  // null: a still camera
  const RenderOptions& o;
  double exposure_s;
  bool rows;         // readout by rows (else columns)
  double r2_valid;   // valid_radius2
  int glare_margin;  // the halo's reach (0 when off)
  std::vector<double> phase;
  std::vector<std::vector<float>> light;

  // The pose that sees map point X: at X's own line for a moving camera.
  std::optional<Pose> pose_seeing(const Eigen::Vector3d& X) const {
    if (!motion) return map_from_cam;
    const auto line = line_seeing(*motion, cam, X, r2_valid);
    if (!line) return std::nullopt;
    return pose_at_line(*motion, cam, *line);
  }
  // The margin that holds a source's optics blur, ISP blur and glare halo.
  int blur_margin(double sigma, int extra) const {
    return extra + static_cast<int>(std::ceil(4.0 * std::hypot(sigma, o.isp_blur_sigma_px))) + glare_margin;
  }
};

// Modulation of a lamp on lines [l0, l1]: the exact exposure integral of its PWM.
std::vector<float> line_modulation(const FrameRaster& f, std::size_t lamp, int l0, int l1) {
  const Lamp& L = f.leds.lamps[lamp];
  std::vector<float> m(static_cast<std::size_t>(l1 - l0 + 1));
  for (int k = l0; k <= l1; ++k) {
    const double c0 = f.phase[lamp] + L.frequency_hz * f.cam.line_time_s * k;
    m[static_cast<std::size_t>(k - l0)] =
        static_cast<float>(pwm_on_fraction(c0, L.frequency_hz * f.exposure_s, L.duty_cycle));
  }
  return m;
}

// Adds a source's box buffer, already blurred by the optics and modulated by the
// rolling shutter, into the frame, after the post-readout (ISP) blur.
void add_source(FrameRaster& f, SourceRaster&& s) {
  gaussian_blur(s.light, s.box.w(), s.box.h(), f.o.isp_blur_sigma_px);
  const int W = f.cam.width, H = f.cam.height;
  for (int y = std::max(0, s.box.y0); y <= std::min(H - 1, s.box.y1); ++y) {
    const float* src = &s.light[static_cast<std::size_t>(y - s.box.y0) * s.box.w()];
    auto& row = f.light[static_cast<std::size_t>(y)];
    if (row.empty()) row.assign(static_cast<std::size_t>(W), 0.0f);
    for (int x = std::max(0, s.box.x0); x <= std::min(W - 1, s.box.x1); ++x) row[x] += src[x - s.box.x0];
  }
}

// The pixel range that a set of image points spans.
struct PixelBounds {
  double umin = 1e300, vmin = 1e300, umax = -1e300, vmax = -1e300;
  void add(const Eigen::Vector2d& p) {
    umin = std::min(umin, p.x()), umax = std::max(umax, p.x());
    vmin = std::min(vmin, p.y()), vmax = std::max(vmax, p.y());
  }
  bool reaches_image(const Camera& cam) const {
    return umax >= -0.5 && vmax >= -0.5 && umin <= cam.width - 0.5 && vmin <= cam.height - 0.5;
  }
  bool inside_image(const Camera& cam) const {
    return umin >= -0.5 && vmin >= -0.5 && umax <= cam.width - 0.5 && vmax <= cam.height - 0.5;
  }
};

// ---- Horizontal disks: the lamps, unmodulated lamps, reflections ----------------------
struct DiskGeometry {
  bool in_front = false, visible = false, on_border = false;
  ImageConic conic;
  Ellipse ellipse;
  Eigen::Vector2d center_px = Eigen::Vector2d::Zero();
  Box box;
  bool small = false;
  // Moving camera: the disk's conic on each line of the box (ideal pixels), from
  // line_conics_first on; line_conic_ok false where the line's pose has no conic.
  int line_conics_first = 0;
  std::vector<Eigen::Matrix3d> line_conics;
  std::vector<char> line_conic_ok;
};

// The truth and the box of a disk in front of the camera: its ellipse (the conic's,
// or a fit to its rim points `rim` when the lens distorts it), its pixel box grown by
// `margin`, whether it is in view and whether the border cuts it.
void finish_disk_geometry(const FrameRaster& f, DiskGeometry& g, const std::vector<Eigen::Vector2d>& rim,
                          const PixelBounds& bounds, int margin) {
  std::optional<Ellipse> e;
  if (!f.cam.has_distortion()) {
    e = ellipse_from_conic(g.conic);
  } else if (const auto fitted = fit_conic_direct(rim)) {
    e = ellipse_from_conic(*fitted);
  }
  if (e) g.ellipse = *e;
  g.box = clip_box(bounds.umin, bounds.vmin, bounds.umax, bounds.vmax, margin, f.cam);
  g.visible = bounds.reaches_image(f.cam) && !g.box.empty();
  g.on_border = g.visible && !bounds.inside_image(f.cam);
  g.small = !e || e->semi_minor_px < 3.0;
}

DiskGeometry still_disk_geometry(const FrameRaster& f, const Eigen::Vector3d& centre, double radius, double sigma) {
  DiskGeometry g;
  const auto C = disk_image_conic(f.cam.K, f.map_from_cam, centre, radius);
  if (!C) return g;
  g.conic = *C;
  constexpr int kRim = 360;
  std::vector<Eigen::Vector2d> rim;
  rim.reserve(kRim);
  PixelBounds bounds;
  for (int k = 0; k < kRim; ++k) {
    const double th = 2.0 * kPi * k / kRim;
    const Eigen::Vector3d Xc =
        f.map_from_cam.to_camera(centre + radius * Eigen::Vector3d(std::cos(th), std::sin(th), 0.0));
    if (!(Xc.z() > 1e-6)) return g;
    if ((Xc.head<2>() / Xc.z()).squaredNorm() > f.r2_valid) return g;  // outside the lens model
    const auto px = project(f.cam, Xc);
    if (!px) return g;
    rim.push_back(*px);
    bounds.add(*px);
  }
  const auto c = project(f.cam, f.map_from_cam.to_camera(centre));
  if (!c) return g;
  g.in_front = true;
  g.center_px = *c;
  // Sampling 360 points leaves at most r (1 - cos 0.5 deg) < 0.01 px unseen for r < 300 px.
  finish_disk_geometry(f, g, rim, bounds, f.blur_margin(sigma, 2));
  return g;
}

// A moving camera's disk: the truth from the pose at the line of the centre's image,
// the box from every rim point seen at its own line, a conic per line of the box.
DiskGeometry moving_disk_geometry(const FrameRaster& f, const Eigen::Vector3d& centre, double radius, double sigma) {
  DiskGeometry g;
  const PoseAtReadoutTime& motion = *f.motion;
  const auto pose_c = f.pose_seeing(centre);
  if (!pose_c) return g;
  const auto C = disk_image_conic(f.cam.K, *pose_c, centre, radius);
  if (!C) return g;
  g.conic = *C;
  constexpr int kRim = 360;
  std::vector<Eigen::Vector2d> rim_c;  // the rim seen from pose_c: the truth's ellipse
  rim_c.reserve(kRim);
  PixelBounds bounds;  // of the rim, each point seen at its own line
  for (int k = 0; k < kRim; ++k) {
    const double th = 2.0 * kPi * k / kRim;
    const Eigen::Vector3d X = centre + radius * Eigen::Vector3d(std::cos(th), std::sin(th), 0.0);
    const auto pose = f.pose_seeing(X);
    if (!pose) return g;
    const auto px = project(f.cam, pose->to_camera(X));
    const Eigen::Vector3d Xc = pose_c->to_camera(X);
    const bool in_model = Xc.z() > 1e-6 && (Xc.head<2>() / Xc.z()).squaredNorm() <= f.r2_valid;
    const auto px_c = in_model ? project(f.cam, Xc) : std::nullopt;
    if (!px || !px_c) return g;
    rim_c.push_back(*px_c);
    bounds.add(*px);
  }
  const auto c = project(f.cam, pose_c->to_camera(centre));
  if (!c) return g;
  g.in_front = true;
  g.center_px = *c;
  // One pixel more than the still box: the outline between two sampled rim points
  // is sheared by at most the motion over those lines.
  finish_disk_geometry(f, g, rim_c, bounds, f.blur_margin(sigma, 3));
  if (!g.visible) return g;
  g.line_conics_first = f.rows ? g.box.y0 : g.box.x0;
  const int n_lines = f.rows ? g.box.h() : g.box.w();
  g.line_conics.resize(static_cast<std::size_t>(n_lines));
  g.line_conic_ok.assign(static_cast<std::size_t>(n_lines), 0);
  for (int k = 0; k < n_lines; ++k) {
    const auto Ck = disk_image_conic(f.cam.K, pose_at_line(motion, f.cam, g.line_conics_first + k), centre, radius);
    if (!Ck) continue;
    g.line_conics[static_cast<std::size_t>(k)] = Ck->C;
    g.line_conic_ok[static_cast<std::size_t>(k)] = 1;
  }
  return g;
}

DiskGeometry disk_geometry(const FrameRaster& f, const Eigen::Vector3d& centre, double radius, double sigma) {
  return f.motion ? moving_disk_geometry(f, centre, radius, sigma) : still_disk_geometry(f, centre, radius, sigma);
}

// Ideal pixel -> point of a horizontal disk's plane in its radii: the inverse of
// K R_cw [r ex, r ey, centre - t] (as for the window below). A moving camera's
// pattern is seen from the pose at the line of the centre's image (the pattern
// moves by the lamp's shear, under a pixel at 2 deg per readout for a 70 px lamp).
Eigen::Matrix3d lamp_from_pixel(const FrameRaster& f, const Eigen::Vector3d& centre, double radius) {
  if (f.o.radiance.is_uniform()) return Eigen::Matrix3d::Identity();
  const Pose pose = f.pose_seeing(centre).value_or(f.map_from_cam);
  const Eigen::Matrix3d R_cw = pose.R.transpose();
  Eigen::Matrix3d Hm;
  Hm.col(0) = f.cam.K * R_cw * Eigen::Vector3d(radius, 0.0, 0.0);
  Hm.col(1) = f.cam.K * R_cw * Eigen::Vector3d(0.0, radius, 0.0);
  Hm.col(2) = f.cam.K * R_cw * (centre - pose.t);
  return Hm.inverse();
}

// Rasterises a disk's light into the frame. `lamp` is the map lamp whose PWM
// modulates it (none: steady light). `truth` (map lamps only) gets the lit lines and
// selects the lamp's radiance pattern, seen through lamp_from_pixel.
void render_disk(FrameRaster& f, const DiskGeometry& g, double brightness, std::optional<std::size_t> lamp,
                 double sigma, LampTruth* truth = nullptr,
                 const Eigen::Matrix3d& lamp_from_px = Eigen::Matrix3d::Identity()) {
  const Eigen::Matrix3d Cm = g.conic.C;
  const auto inside = [&Cm](const Eigen::Vector2d& p) {
    const Eigen::Vector3d x(p.x(), p.y(), 1.0);
    return x.dot(Cm * x);
  };
  SourceRaster s;
  s.box = g.box;
  if (g.line_conics.empty()) {
    s.light = coverage(f.cam, g.box, inside, f.o.supersample, g.small);
  } else {
    const auto inside_at_line = [&g](const Eigen::Vector2d& p, int line) {
      const std::size_t k = static_cast<std::size_t>(line - g.line_conics_first);
      if (!g.line_conic_ok[k]) return 1.0;
      const Eigen::Vector3d x(p.x(), p.y(), 1.0);
      return x.dot(g.line_conics[k] * x);
    };
    s.light = coverage_per_line(f.cam, g.box, inside_at_line, f.o.supersample, g.small, f.rows);
  }
  if (truth && !f.o.radiance.is_uniform())
    detail::weight_by_radiance(s.light, f.cam, g.box, lamp_from_px, f.o.radiance, truth->radiance_angle_rad);
  // The lens blurs the scene at every instant; the rolling shutter then samples
  // each line's exposure window: pixel = (blur * disk) * m(line). The optics blur
  // the outline, not the stripes (the blurred disk spreads into neighbouring
  // lines, which carry those lines' modulation).
  gaussian_blur(s.light, g.box.w(), g.box.h(), sigma);
  // The glare halo is light of the same instant too: before the modulation.
  detail::apply_glare(s.light, g.box.w(), g.box.h(), f.o.glare);
  if (truth)
    std::tie(truth->lit_first_line, truth->lit_last_line) =
        detail::lit_line_range(s.light, g.box, brightness, f.cam, f.o);
  std::vector<float> mod;
  if (lamp)
    mod = f.rows ? line_modulation(f, *lamp, g.box.y0, g.box.y1) : line_modulation(f, *lamp, g.box.x0, g.box.x1);
  for (int j = 0; j < g.box.h(); ++j)
    for (int i = 0; i < g.box.w(); ++i) {
      float& v = s.light[static_cast<std::size_t>(j) * g.box.w() + i];
      if (v == 0.0f) continue;
      const float m = lamp ? mod[static_cast<std::size_t>(f.rows ? j : i)] : 1.0f;
      v *= static_cast<float>(brightness) * m;
    }
  add_source(f, std::move(s));
}

// How far the image of X moves during the exposure of the line that sees it.
double line_motion_blur_px(const FrameRaster& f, const Eigen::Vector3d& X) {
  const auto line = line_seeing(*f.motion, f.cam, X, f.r2_valid);
  if (!line) return 0.0;
  const double tau = *line * f.cam.line_time_s;
  const auto a = project(f.cam, (*f.motion)(tau).to_camera(X));
  const auto b = project(f.cam, (*f.motion)(tau + f.exposure_s).to_camera(X));
  return a && b ? (*a - *b).norm() : 0.0;
}

// The map lamps: their truth, and their light when lit.
std::vector<LampTruth> render_lamps(FrameRaster& f, double& motion_blur_px) {
  std::vector<LampTruth> truths(f.leds.lamps.size());
  for (std::size_t i = 0; i < f.leds.lamps.size(); ++i) {
    const Lamp& L = f.leds.lamps[i];
    LampTruth& t = truths[i];
    t.map_index = i;
    t.id = L.id;
    t.frequency_hz = L.frequency_hz;
    t.duty_cycle = L.duty_cycle;
    // A global shutter (line_time_s = 0) shows no stripes: period 0 by convention.
    t.stripe_period_lines = f.cam.line_time_s > 0.0 ? 1.0 / (L.frequency_hz * f.cam.line_time_s) : 0.0;
    t.phase = f.phase[i];
    const DiskGeometry g = disk_geometry(f, L.position_m, L.radius_m, f.o.blur_sigma_px);
    t.in_front = g.in_front;
    t.visible = g.visible;
    t.on_border = g.on_border;
    t.conic_undistorted = g.conic;
    t.ellipse = g.ellipse;
    t.center_px = g.center_px;
    t.radiance_angle_rad = radiance_angle(f.o.phase_seed, i);
    if (g.visible && f.o.lamp_brightness > 0.0)
      render_disk(f, g, f.o.lamp_brightness, i, f.o.blur_sigma_px, &t, lamp_from_pixel(f, L.position_m, L.radius_m));
    if (f.motion && g.visible) motion_blur_px = std::max(motion_blur_px, line_motion_blur_px(f, L.position_m));
  }
  return truths;
}

// A window: a horizontal rectangle; ideal pixels map to its plane by the inverse of
// H = K [R_cw ex, R_cw ey, R_cw (p - t)]. A moving camera sees it from the pose at
// its centre's line (a distractor: its shear does not matter).
void render_window(FrameRaster& f, const Distractor& d, double sigma) {
  const auto window_pose = f.pose_seeing(d.position_m);
  if (!window_pose) return;
  const Eigen::Vector3d ex(std::cos(d.yaw_rad), std::sin(d.yaw_rad), 0.0), ey(-ex.y(), ex.x(), 0.0);
  const Eigen::Matrix3d R_cw = window_pose->R.transpose();
  Eigen::Matrix3d Hm;
  Hm.col(0) = f.cam.K * R_cw * ex;
  Hm.col(1) = f.cam.K * R_cw * ey;
  Hm.col(2) = f.cam.K * R_cw * (d.position_m - window_pose->t);
  Eigen::FullPivLU<Eigen::Matrix3d> lu(Hm);
  if (!lu.isInvertible()) return;
  const Eigen::Matrix3d Hinv = lu.inverse();
  const double hx = 0.5 * d.size_m.x(), hy = 0.5 * d.size_m.y();
  PixelBounds bounds;
  constexpr int kEdge = 64;
  for (int k = 0; k < 4 * kEdge; ++k) {
    const int side = k / kEdge;
    const double s = -1.0 + 2.0 * (k % kEdge) / kEdge;
    const double a = side == 0 ? s * hx : side == 1 ? hx : side == 2 ? -s * hx : -hx;
    const double b = side == 0 ? -hy : side == 1 ? s * hy : side == 2 ? hy : -s * hy;
    const Eigen::Vector3d Xc = window_pose->to_camera(d.position_m + a * ex + b * ey);
    if (!(Xc.z() > 1e-6) || (Xc.head<2>() / Xc.z()).squaredNorm() > f.r2_valid) return;
    const auto px = project(f.cam, Xc);
    if (!px) return;
    bounds.add(*px);
  }
  if (!(d.brightness > 0.0)) return;
  const Box box = clip_box(bounds.umin, bounds.vmin, bounds.umax, bounds.vmax, f.blur_margin(sigma, 2), f.cam);
  if (box.empty() || !bounds.reaches_image(f.cam)) return;
  const auto inside = [&Hinv, hx, hy](const Eigen::Vector2d& p) {
    const Eigen::Vector3d q = Hinv * Eigen::Vector3d(p.x(), p.y(), 1.0);
    if (!(q.z() > 0.0)) return 1.0;
    return std::max(std::abs(q.x() / q.z()) - hx, std::abs(q.y() / q.z()) - hy);
  };
  SourceRaster s;
  s.box = box;
  s.light = coverage(f.cam, box, inside, f.o.supersample, box.w() < 8 || box.h() < 8);
  gaussian_blur(s.light, box.w(), box.h(), sigma);
  detail::apply_glare(s.light, box.w(), box.h(), f.o.glare);
  for (auto& v : s.light) v *= static_cast<float>(d.brightness);
  add_source(f, std::move(s));
}

// The light that is not a map lamp's: unmodulated lamps, reflections, windows.
void render_distractors(FrameRaster& f) {
  for (const Distractor& d : f.o.distractors) {
    const double sigma = std::sqrt(f.o.blur_sigma_px * f.o.blur_sigma_px + d.blur_sigma_px * d.blur_sigma_px);
    if (d.kind == Distractor::Kind::kWindow) {
      render_window(f, d, sigma);
      continue;
    }
    const DiskGeometry g = disk_geometry(f, d.position_m, d.radius_m, sigma);
    if (!g.visible || !(d.brightness > 0.0)) continue;
    std::optional<std::size_t> lamp;
    if (d.kind == Distractor::Kind::kReflection) lamp = d.source_lamp;
    render_disk(f, g, d.brightness, lamp, sigma);
  }
}

// The renderer of render_frame and render_frame_moving: `motion` null draws every line
// from map_from_cam, otherwise line k from (*motion)(k * line_time_s) (map_from_cam is
// then its pose at line 0).
RenderedFrame render_frame_impl(const Camera& cam, const LedMap& leds, const Pose& map_from_cam,
                                const PoseAtReadoutTime* motion, double frame_time_s, const RenderOptions& o,
                                std::uint64_t seed) {
  check_render_inputs(cam, leds, map_from_cam, frame_time_s, o);
  const double exposure_s = o.exposure_s > 0.0 ? o.exposure_s : cam.exposure_s > 0.0 ? cam.exposure_s : 100e-6;
  FrameRaster f{cam,
                leds,
                map_from_cam,
                motion,
                o,
                exposure_s,
                cam.readout == Readout::kRows,
                detail::valid_radius2(cam),
                glare_halo_radius_px(o.glare),
                pwm_phases(leds, frame_time_s, o.phase_seed),
                std::vector<std::vector<float>>(static_cast<std::size_t>(cam.height))};

  RenderedFrame out;
  out.lamps = render_lamps(f, out.motion_blur_px);
  render_distractors(f);
  // 16-bit samples are stored in native byte order (write_png handles it).
  out.image = detail::expose_sensor(f.light, cam, o, seed);
  return out;
}

}  // namespace

double pwm_on_fraction(double c0, double width_cycles, double duty) noexcept {
  if (!is_finite(c0) || !is_finite(width_cycles) || !is_finite(duty)) return 0.0;
  duty = std::clamp(duty, 0.0, 1.0);
  const double a = c0 - std::floor(c0);  // the wave has period 1: shift for precision
  if (!(width_cycles > 0.0)) return a < duty ? 1.0 : 0.0;
  const double f = (pwm_on_time(a + width_cycles, duty) - pwm_on_time(a, duty)) / width_cycles;
  return std::clamp(f, 0.0, 1.0);
}

RenderedFrame render_frame(const Camera& cam, const LedMap& leds, const Pose& map_from_cam, double frame_time_s,
                           const RenderOptions& o, std::uint64_t seed) {
  return render_frame_impl(cam, leds, map_from_cam, nullptr, frame_time_s, o, seed);
}

RenderedFrame render_frame_moving(const Camera& cam, const LedMap& leds, const PoseAtReadoutTime& map_from_cam_at,
                                  double frame_time_s, const RenderOptions& o, std::uint64_t seed) {
  if (!map_from_cam_at) throw std::invalid_argument("render_frame_moving: no pose function");
  const Pose p0 = map_from_cam_at(0.0);
  check(is_finite(p0.R) && is_finite(p0.t), "pose at readout time 0 has NaN/Inf entries");
  return render_frame_impl(cam, leds, p0, &map_from_cam_at, frame_time_s, o, seed);
}

}  // namespace vlcloc
