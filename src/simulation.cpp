// The simulator's dataset writer: a scene rendered frame by frame into a dataset
// folder (include/vlcloc/simulator.hpp, docs/simulator.md).
#include <vlcloc/attitude.hpp>
#include <vlcloc/dataset.hpp>
#include <vlcloc/simulator.hpp>

#include "splitmix64.hpp"

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>

namespace fs = std::filesystem;

namespace vlcloc {
namespace {

using detail::splitmix64;

// The angle sensor's samples from 0.2 s before the first frame (t = 0) to 0.2 s after
// the last (t_last_s): the true attitude turned by a Gauss-Markov error (docs/simulator.md).
std::vector<AttitudeSample> simulate_imu(const SimulationScene& scene, std::uint64_t seed, std::int64_t start_ns,
                                         double t_last_s) {
  std::vector<AttitudeSample> imu;
  const double t_end = t_last_s + 0.2;
  const auto& a = scene.attitude_noise;
  const double dt = 1.0 / scene.imu_rate_hz;
  const double phi = std::exp(-dt / a.correlation_time_s);
  const double wf = std::clamp(a.white_fraction, 0.0, 1.0);
  const Eigen::Vector3d sigma(a.gravity_sigma_rad, a.gravity_sigma_rad, a.yaw_sigma_rad);
  const Eigen::Vector3d s_bias = sigma * std::sqrt(1.0 - wf), s_white = sigma * std::sqrt(wf);
  std::mt19937_64 rng(splitmix64(seed ^ 0x1A2B3C4D5E6F7081ull));
  std::normal_distribution<double> N(0.0, 1.0);
  Eigen::Vector3d bias(s_bias.x() * N(rng), s_bias.y() * N(rng), s_bias.z() * N(rng));  // stationary start
  const Eigen::Matrix3d R_enu_map = enu_from_map(scene.leds.map_north_rad);
  // bias_step_s > 0: the Gauss-Markov values at knots bias_step_s apart, linear between.
  const double step = a.bias_step_s;
  const double phi_knot = step > 0.0 ? std::exp(-step / a.correlation_time_s) : 0.0;
  Eigen::Vector3d knot0 = bias, knot1 = bias;
  double knot1_t = -0.2;
  const auto advance_knot = [&] {
    knot0 = knot1;
    for (int j = 0; j < 3; ++j)
      knot1[j] = phi_knot * knot1[j] + s_bias[j] * std::sqrt(1.0 - phi_knot * phi_knot) * N(rng);
    knot1_t += step;
  };
  for (long k = 0;; ++k) {
    const double t = -0.2 + k * dt;
    if (t > t_end) break;
    if (step > 0.0) {
      while (knot1_t < t || k == 0) {
        advance_knot();
        if (k == 0) break;
      }
      const double u = std::clamp(1.0 - (knot1_t - t) / step, 0.0, 1.0);
      bias = (1.0 - u) * knot0 + u * knot1;
    } else if (k > 0) {
      for (int j = 0; j < 3; ++j) bias[j] = phi * bias[j] + s_bias[j] * std::sqrt(1.0 - phi * phi) * N(rng);
    }
    const Eigen::Vector3d e(bias.x() + s_white.x() * N(rng), bias.y() + s_white.y() * N(rng),
                            bias.z() + s_white.z() * N(rng));
    const Eigen::Matrix3d R_true = R_enu_map * trajectory_pose(scene.trajectory, scene.frame_rate_hz, t).R;
    const Eigen::Matrix3d R_meas = rot_z(e.z()) * rot_x(e.x()) * rot_y(e.y()) * R_true;
    imu.push_back(
        {start_ns + static_cast<std::int64_t>(std::llround(t * 1e9)), Eigen::Quaterniond(R_meas).normalized()});
  }
  return imu;
}

// One truth.csv row per visible lamp of frame i.
int write_truth_rows(std::FILE* truth, std::int64_t timestamp_ns, int i, const std::vector<LampTruth>& lamps) {
  int visible = 0;
  for (const LampTruth& l : lamps) {
    if (!l.visible) continue;
    ++visible;
    const Eigen::Matrix3d& C = l.conic_undistorted.C;
    std::fprintf(truth,
                 "%" PRId64
                 ",%d,%s,%zu,%d,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.4f,%.6f,%.6f,%.6f,%.6f,"
                 "%.12g,%.12g,%.12g,%.12g,%.12g,%.12g\n",
                 timestamp_ns, i, l.id.c_str(), l.map_index, l.on_border ? 1 : 0, l.center_px.x(), l.center_px.y(),
                 l.ellipse.center_px.x(), l.ellipse.center_px.y(), l.ellipse.semi_major_px, l.ellipse.semi_minor_px,
                 rad_to_deg(l.ellipse.angle_rad), l.stripe_period_lines, l.phase, l.frequency_hz, l.duty_cycle, C(0, 0),
                 C(0, 1), C(0, 2), C(1, 1), C(1, 2), C(2, 2));
  }
  return visible;
}

}  // namespace

SimulationSummary simulate_dataset(const SimulationScene& scene, const std::string& out_dir, std::uint64_t seed,
                                   int frames_override, const std::function<void(int, int)>& progress) {
  if (const auto e = validate(scene.camera)) throw std::invalid_argument("simulate: camera: " + std::string(*e));
  if (const auto e = validate(scene.leds)) throw std::invalid_argument("simulate: leds: " + *e);
  if (!(scene.frame_rate_hz > 0.0)) throw std::invalid_argument("simulate: frame_rate_hz must be > 0");
  if (scene.write_imu && !(scene.imu_rate_hz > 0.0)) throw std::invalid_argument("simulate: imu_rate_hz must be > 0");
  const bool jpeg = scene.image_format == SimulationScene::ImageFormat::kJpeg;
  if (jpeg && scene.render.bit_depth != 8) throw std::invalid_argument("simulate: JPEG frames need render.bit_depth 8");
  if (jpeg && (scene.jpeg_quality < 1 || scene.jpeg_quality > 100))
    throw std::invalid_argument("simulate: jpeg_quality must be in [1, 100]");
  const int n = frames_override > 0 ? frames_override : scene_frame_count(scene);
  const std::int64_t start_ns = static_cast<std::int64_t>(std::llround(scene.start_time_s * 1e9));
  const auto frame_ns = [&](int i) {
    return start_ns + static_cast<std::int64_t>(std::llround(i * 1e9 / scene.frame_rate_hz));
  };

  Dataset ds;
  ds.root = out_dir;
  ds.camera = scene.camera;
  ds.leds = scene.leds;
  for (int i = 0; i < n; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, jpeg ? "%06d.jpg" : "%06d.png", i);
    const std::int64_t t = frame_ns(i);
    ds.frames.push_back({t, name});
    ds.groundtruth.push_back({t, trajectory_pose(scene.trajectory, scene.frame_rate_hz, (t - start_ns) * 1e-9)});
  }
  if (scene.write_imu) ds.imu = simulate_imu(scene, seed, start_ns, (frame_ns(n - 1) - start_ns) * 1e-9);
  write_dataset_index(out_dir, ds);

  const std::string truth_path = (fs::path(out_dir) / "truth.csv").string();
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> truth(std::fopen(truth_path.c_str(), "w"), std::fclose);
  if (!truth) throw DatasetError(truth_path, 0, "file", "cannot write");
  std::fprintf(truth.get(),
               "timestamp_ns,frame,lamp_id,map_index,on_border,center_u,center_v,ellipse_u,ellipse_v,"
               "semi_major_px,semi_minor_px,angle_deg,stripe_period_lines,phase_cycles,frequency_hz,duty_cycle,"
               "c11,c12,c13,c22,c23,c33\n");
  RenderOptions ro = scene.render;
  ro.phase_seed = splitmix64(seed ^ splitmix64(scene.render.phase_seed));
  SimulationSummary sum;
  sum.frames = n;
  sum.imu_samples = static_cast<int>(ds.imu.size());
  long visible_total = 0;
  std::vector<double> blur;
  for (int i = 0; i < n; ++i) {
    const auto& f = ds.frames[static_cast<std::size_t>(i)];
    const std::uint64_t frame_seed = splitmix64(seed + 0x5157ull * (i + 1));
    RenderedFrame r;
    if (scene.motion_during_readout) {
      // Line k from the pose at timestamp + k * line_time_s (groundtruth.csv: the pose at line 0).
      const double t_frame = (f.timestamp_ns - start_ns) * 1e-9;
      const PoseAtReadoutTime pose_at = [&](double tau) {
        return trajectory_pose(scene.trajectory, scene.frame_rate_hz, t_frame + tau);
      };
      r = render_frame_moving(scene.camera, scene.leds, pose_at, f.timestamp_ns * 1e-9, ro, frame_seed);
      blur.push_back(r.motion_blur_px);
    } else {
      r = render_frame(scene.camera, scene.leds, ds.groundtruth[static_cast<std::size_t>(i)].map_from_cam,
                       f.timestamp_ns * 1e-9, ro, frame_seed);
    }
    if (jpeg)
      write_image(ds.frame_path(static_cast<std::size_t>(i)), r.image, scene.jpeg_quality);
    else
      write_png(ds.frame_path(static_cast<std::size_t>(i)), r.image);
    const int visible = write_truth_rows(truth.get(), f.timestamp_ns, i, r.lamps);
    visible_total += visible;
    if (visible == 0) ++sum.frames_without_lamp;
    if (progress) progress(i + 1, n);
  }
  if (std::fclose(truth.release()) != 0) throw DatasetError(truth_path, 0, "file", "write failed");
  sum.mean_lamps_visible = n > 0 ? static_cast<double>(visible_total) / n : 0.0;
  if (!blur.empty()) {
    std::sort(blur.begin(), blur.end());
    sum.median_motion_blur_px = blur[blur.size() / 2];
    sum.max_motion_blur_px = blur.back();
  }
  return sum;
}

}  // namespace vlcloc
