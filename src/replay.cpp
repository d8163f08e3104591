// Dataset replay: frames in parallel (blocks of consecutive frames so tracking
// works inside each), video frames decoded once in order and handed to the
// workers, results in frame order, summary against the ground truth.
#include <vlcloc/replay.hpp>

#include <vlcloc/attitude.hpp>
#include <vlcloc/json.hpp>
#include <vlcloc/video.hpp>

#include "clock.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

namespace vlcloc {

namespace {

namespace fs = std::filesystem;
using detail::Clock;
using detail::ms_since;

// The frames of the videos that frames.csv names (NAME#INDEX rows), decoded on
// one thread, each video once and front to back, and handed to the workers by
// row (twice for the rows that also warm the next block's track: `takes`). At most
// `capacity` decoded frames wait for their workers. Rows of a video
// out of order, past its end, or of a video that cannot be opened come back as
// an error naming frames.csv's line and field; the other rows are unaffected.
class VideoFeed {
 public:
  VideoFeed(const Dataset& ds, std::size_t capacity, std::vector<int> takes)
      : ds_(ds), capacity_(std::max<std::size_t>(capacity, 1)), takes_(std::move(takes)) {
    const std::size_t n = ds.frames.size();
    names_.resize(n);
    slots_.resize(n);
    takes_.resize(n, 1);
    bool any = false;
    for (std::size_t i = 0; i < n; ++i) {
      names_[i] = parse_video_frame_name(ds.frames[i].filename);
      any = any || names_[i].has_value();
    }
    if (any) thread_ = std::thread([this] { run(); });
  }
  ~VideoFeed() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    changed_.notify_all();
    if (thread_.joinable()) thread_.join();
  }
  VideoFeed(const VideoFeed&) = delete;
  VideoFeed& operator=(const VideoFeed&) = delete;

  bool is_video(std::size_t i) const { return names_[i].has_value(); }

  // Waits for row i's frame; false with `error` set when it cannot be had.
  bool take(std::size_t i, Image& img, std::string& error) {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return slots_[i].state != Slot::kPending; });
    Slot& s = slots_[i];
    const bool ok = s.state == Slot::kReady;
    const bool last = ++s.taken >= takes_[i];
    if (ok) {
      img = last ? std::move(s.image) : s.image;
      if (last) --buffered_;
    } else {
      error = last ? std::move(s.error) : s.error;
    }
    if (last) {
      s = Slot{};
      s.state = Slot::kTaken;
    }
    lock.unlock();
    changed_.notify_all();
    return ok;
  }

 private:
  struct Slot {
    enum State { kPending, kReady, kFailed, kTaken } state = kPending;
    int taken = 0;
    Image image;
    std::string error;
  };
  struct Video {
    std::optional<VideoReader> reader;
    std::string open_error;
    std::int64_t last_index = -1;  // of the last row served
  };

  void run() {
    std::map<std::string, Video> videos;
    const std::string csv = (fs::path(ds_.root) / "frames.csv").string();
    for (std::size_t i = 0; i < names_.size(); ++i) {
      if (!names_[i]) continue;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        changed_.wait(lock, [&] { return stop_ || buffered_ < capacity_; });
        if (stop_) break;
      }
      const VideoFrameName& v = *names_[i];
      const std::string where = csv + ":" + std::to_string(ds_.frames[i].line) + ": filename: ";
      const std::string path = (fs::path(ds_.root) / "frames" / v.video).string();
      auto [it, first] = videos.try_emplace(v.video);
      Video& video = it->second;
      if (first) {
        try {
          video.reader.emplace(path, /*grey=*/true);
        } catch (const DatasetError& e) {
          video.open_error = e.message;
        }
      }
      Slot s;
      s.state = Slot::kFailed;
      if (!video.reader) {
        s.error = where + "cannot read video " + path + ": " + video.open_error;
      } else if (v.index <= video.last_index) {
        s.error = where + "frame " + std::to_string(v.index) + " of " + v.video + " after frame " +
                  std::to_string(video.last_index) + " (rows of one video need increasing indices; a video is read once, in order)";
      } else if (!video.reader->skip_to(v.index) || !video.reader->read(s.image)) {
        s.error = where + "frame " + std::to_string(v.index) + " is past the end of " + v.video + " (" +
                  std::to_string(video.reader->next_index()) + " frames)";
      } else {
        s.state = Slot::kReady;
        video.last_index = v.index;
      }
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (s.state == Slot::kReady) ++buffered_;
        slots_[i] = std::move(s);
      }
      changed_.notify_all();
    }
  }

  const Dataset& ds_;
  const std::size_t capacity_;
  std::vector<int> takes_;
  std::vector<std::optional<VideoFrameName>> names_;
  std::vector<Slot> slots_;
  std::size_t buffered_ = 0;
  bool stop_ = false;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::thread thread_;
};

void process_frame(const Dataset& ds, const Localizer& loc, const ReplayOptions& opt, std::size_t i,
                   VideoFeed& videos, LocalizerTrack& track, FrameOutcome& out) {
  const FrameRecord& f = ds.frames[i];
  out.index = i;
  out.timestamp_ns = f.timestamp_ns;
  out.filename = f.filename;
  const auto t0 = Clock::now();
  Image img;
  const auto not_read = [&](std::string why) {
    out.warning = std::move(why);
    out.result.reason = Reason::kInvalidInput;
    out.result.why = "image not read";
    out.result.timestamp_ns = f.timestamp_ns;
    track = LocalizerTrack{};
  };
  if (videos.is_video(i)) {
    std::string error;
    if (!videos.take(i, img, error)) return not_read(std::move(error));
    out.image_read = true;
  } else {
    try {
      // Grey: the decoder's own conversion, done once here instead of per search.
      img = read_image(ds.frame_path(i), ImageReadMode::kGrey);
      out.image_read = true;
    } catch (const std::exception& e) {
      return not_read(e.what());
    }
  }
  out.read_ms = ms_since(t0);
  std::optional<Eigen::Quaterniond> q;
  if (ds.has_imu()) {
    q = interpolate_attitude(ds.imu, f.timestamp_ns);
    if (!q) out.warning = "no attitude within one sample of this frame";
  }
  out.attitude_used = q.has_value();
  // The sensor's rotation over the readout (the time model, docs/localizer.md).
  std::optional<ReadoutMotion> rotation;
  if (q && loc.options().per_line_motion)
    rotation = readout_rotation_from_imu(ds.imu, f.timestamp_ns, readout_duration_s(loc.camera()));
  out.result = loc.localize(img.view(), f.timestamp_ns, q, rotation, &track);
  if (!opt.keep_decodes) out.result.decode = DecodeResult{};
  if (out.result.ok() && ds.has_groundtruth()) {
    if (const auto gt = groundtruth_at(ds, f.timestamp_ns)) {
      out.position_error_m = (out.result.map_from_cam.t - gt->t).norm();
      out.yaw_error_rad = yaw_difference_rad(out.result.map_from_cam.R, gt->R);
    }
  }
}

std::ofstream open_out(const std::string& path) {
  std::ofstream os(path);
  if (!os) throw std::runtime_error("cannot write " + path);
  return os;
}

}  // namespace

ErrorStats error_stats(std::vector<double> v) {
  ErrorStats s;
  s.count = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  const auto q = [&v](double p) {
    const double pos = p * (v.size() - 1);
    const std::size_t k = static_cast<std::size_t>(pos);
    const double f = pos - k;
    return k + 1 < v.size() ? v[k] * (1 - f) + v[k + 1] * f : v[k];
  };
  s.median = q(0.5);
  s.p90 = q(0.9);
  s.max = v.back();
  double ss = 0.0;
  for (const double x : v) ss += x * x;
  s.rmse = std::sqrt(ss / v.size());
  return s;
}

ReplayResult replay_dataset(const Dataset& ds, const ReplayOptions& opt) {
  const auto t0 = Clock::now();
  const Localizer loc(ds.camera, ds.leds, opt.localizer);
  ReplayResult r;
  const std::size_t n = ds.frames.size();
  r.frames.resize(n);
  int threads = opt.threads > 0 ? opt.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = static_cast<int>(std::min<std::size_t>(threads, std::max<std::size_t>(n, 1)));
  std::atomic<std::size_t> done{0};
  std::mutex progress_mutex;
  // Blocks of block_frames consecutive frames, handed out in order; each block is one
  // tracking run, its track warmed on the previous block's last warm_up_frames (their
  // results dropped) so that its first frame has the velocity and compass offset a
  // stream would have; it searches the whole frame there and every full_search_every
  // frames after. Each frame's result depends on its block and warm-up only, not on the
  // thread count.
  const std::size_t block =
      opt.block_frames > 0 ? static_cast<std::size_t>(opt.block_frames) : std::max<std::size_t>(n, 1);
  const std::size_t warm = std::min<std::size_t>(static_cast<std::size_t>(std::max(0, opt.warm_up_frames)), block);
  const std::size_t blocks = (n + block - 1) / block;
  threads =
      static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(threads), std::max<std::size_t>(blocks, 1)));
  std::vector<int> takes(n, 1);  // a video frame that warms the next block is taken twice
  for (std::size_t b = 1; b < blocks; ++b)
    for (std::size_t i = b * block - warm; i < b * block; ++i) takes[i] = 2;
  VideoFeed videos(ds, static_cast<std::size_t>(threads) * (block + warm) + static_cast<std::size_t>(threads) + warm,
                   std::move(takes));
  std::atomic<std::size_t> next_block{0};
  const auto work = [&] {
    for (std::size_t b = next_block++; b < blocks; b = next_block++) {
      LocalizerTrack track;
      const std::size_t start = b * block;
      if (start > 0) {
        FrameOutcome dropped;
        for (std::size_t i = start - warm; i < start; ++i) process_frame(ds, loc, opt, i, videos, track, dropped);
        track.previous.reset();
      }
      for (std::size_t i = start, end = std::min(n, start + block); i < end; ++i) {
        process_frame(ds, loc, opt, i, videos, track, r.frames[i]);
        const std::size_t d = ++done;
        if (opt.progress) {
          std::lock_guard<std::mutex> lock(progress_mutex);
          opt.progress(d, n);
        }
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (auto& th : pool) th.join();

  ReplaySummary& s = r.summary;
  s.frames = n;
  s.threads = threads;
  s.solver = std::string(to_string(opt.localizer.solver));
  s.has_groundtruth = ds.has_groundtruth();
  std::vector<double> pos, yaw;
  for (const auto& f : r.frames) {
    if (!f.image_read) ++s.unreadable_images;
    const bool two = f.result.lamps_matched >= 2;
    if (two) ++s.frames_with_2plus_lamps;
    if (f.result.ok()) {
      ++s.localized;
      if (two) ++s.localized_with_2plus_lamps;
    }
    s.read_s += f.read_ms * 1e-3;
    s.decode_s += f.result.decode_ms * 1e-3;
    s.solve_s += f.result.solve_ms * 1e-3;
    if (f.position_error_m) pos.push_back(*f.position_error_m);
    if (f.yaw_error_rad) yaw.push_back(std::abs(rad_to_deg(*f.yaw_error_rad)));
  }
  s.position_error_m = error_stats(pos);
  s.yaw_error_deg = error_stats(yaw);
  s.wall_s = ms_since(t0) * 1e-3;
  s.frames_per_s = s.wall_s > 0 ? n / s.wall_s : 0.0;
  return r;
}

void write_tum_trajectory(const std::string& path, const ReplayResult& r) {
  auto os = open_out(path);
  for (const auto& f : r.frames)
    if (f.result.ok()) write_tum(os, f.timestamp_ns, f.result.map_from_cam);
}

void write_frame_table_csv(const std::string& path, const ReplayResult& r) {
  auto os = open_out(path);
  os << "index,timestamp_ns,filename,ok,reason,method,refined,lamps_detected,lamps_matched,lamp_ids,"
        "residual_px,sigma_m,x,y,z,qw,qx,qy,qz,position_error_m,yaw_error_deg,read_ms,decode_ms,solve_ms,why\n";
  os << std::setprecision(9);
  for (const auto& f : r.frames) {
    const auto& res = f.result;
    std::string ids;
    for (const auto& id : res.lamp_ids) ids += (ids.empty() ? "" : ";") + id;
    std::string why = res.why + (f.warning.empty() ? "" : " [" + f.warning + "]");
    std::replace(why.begin(), why.end(), '"', '\'');
    const Eigen::Quaterniond q = res.map_from_cam.quaternion();
    os << f.index << ',' << f.timestamp_ns << ',' << f.filename << ',' << (res.ok() ? 1 : 0) << ','
       << to_string(res.reason) << ',' << to_string(res.method) << ',' << (res.refined ? 1 : 0) << ','
       << res.lamps_detected << ',' << res.lamps_matched << ',' << ids << ',' << res.residual_px << ','
       << res.position_sigma_m << ',';
    if (res.ok())
      os << res.map_from_cam.t.x() << ',' << res.map_from_cam.t.y() << ',' << res.map_from_cam.t.z() << ',' << q.w()
         << ',' << q.x() << ',' << q.y() << ',' << q.z() << ',';
    else
      os << ",,,,,,,";
    if (f.position_error_m) os << *f.position_error_m;
    os << ',';
    if (f.yaw_error_rad) os << rad_to_deg(*f.yaw_error_rad);
    os << ',' << f.read_ms << ',' << res.decode_ms << ',' << res.solve_ms << ",\"" << why << "\"\n";
  }
}

std::string summary_text(const ReplaySummary& s) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(1);
  o << "frames: " << s.frames << ", localized: " << s.localized << " (" << 100.0 * s.coverage() << "%)";
  o << "; with >= 2 lamps matched: " << s.localized_with_2plus_lamps << "/" << s.frames_with_2plus_lamps << " ("
    << 100.0 * s.coverage_2plus() << "%)\n";
  if (s.unreadable_images) o << "unreadable images: " << s.unreadable_images << "\n";
  o << "solver: " << s.solver << ", threads: " << s.threads << ", " << s.frames_per_s << " frames/s";
  const double busy = s.read_s + s.decode_s + s.solve_s;
  if (busy > 0)
    o << " (time: " << 100.0 * s.read_s / busy << "% reading images, " << 100.0 * s.decode_s / busy
      << "% stripe decoding, " << 100.0 * s.solve_s / busy << "% solving)";
  o << "\n";
  if (s.has_groundtruth && s.position_error_m.count) {
    o << "position error: median " << 1e3 * s.position_error_m.median << " mm, p90 " << 1e3 * s.position_error_m.p90
      << " mm, max " << 1e3 * s.position_error_m.max << " mm, rmse " << 1e3 * s.position_error_m.rmse << " mm\n";
    o << std::setprecision(2) << "yaw error: median " << s.yaw_error_deg.median << " deg, p90 " << s.yaw_error_deg.p90
      << " deg, max " << s.yaw_error_deg.max << " deg\n";
  } else if (!s.has_groundtruth) {
    o << "no groundtruth.csv: no error statistics\n";
  }
  return o.str();
}

void write_report_json(const std::string& path, const ReplayResult& r, const Dataset& ds) {
  auto os = open_out(path);
  const ReplaySummary& s = r.summary;
  os << std::setprecision(10);
  const auto stats = [&os](const char* name, const ErrorStats& e, double scale) {
    os << "\"" << name << "\": {\"count\": " << e.count << ", \"median\": " << e.median * scale
       << ", \"p90\": " << e.p90 * scale << ", \"max\": " << e.max * scale << ", \"rmse\": " << e.rmse * scale << "}";
  };
  os << "{\n  \"dataset\": " << json_string(ds.root) << ",\n  \"camera_format\": "
     << json_string(to_string(ds.camera_format)) << ",\n  \"solver\": " << json_string(s.solver) << ",\n  \"threads\": "
     << s.threads << ",\n  \"frames\": " << s.frames << ",\n  \"localized\": " << s.localized
     << ",\n  \"coverage\": " << s.coverage() << ",\n  \"frames_with_2plus_lamps\": " << s.frames_with_2plus_lamps
     << ",\n  \"coverage_2plus_lamps\": " << s.coverage_2plus() << ",\n  \"unreadable_images\": "
     << s.unreadable_images << ",\n  \"has_groundtruth\": " << (s.has_groundtruth ? "true" : "false") << ",\n  ";
  stats("position_error_mm", s.position_error_m, 1e3);
  os << ",\n  ";
  stats("yaw_error_deg", s.yaw_error_deg, 1.0);
  os << ",\n  \"wall_s\": " << s.wall_s << ",\n  \"frames_per_s\": " << s.frames_per_s << ",\n  \"time_s\": {\"read_images\": "
     << s.read_s << ", \"decode\": " << s.decode_s << ", \"solve\": " << s.solve_s << "},\n  \"failures\": {";
  std::map<std::string, int> reasons;
  for (const auto& f : r.frames)
    if (!f.result.ok()) ++reasons[std::string(to_string(f.result.reason))];
  bool first = true;
  for (const auto& [k, v] : reasons) {
    os << (first ? "" : ", ") << "\"" << k << "\": " << v;
    first = false;
  }
  // Which path localized the frames (LocalizationMethod: conics, centres, or both).
  os << "},\n  \"methods\": {";
  std::map<std::string, int> methods;
  for (const auto& f : r.frames)
    if (f.result.ok()) ++methods[std::string(to_string(f.result.method))];
  first = true;
  for (const auto& [k, v] : methods) {
    os << (first ? "" : ", ") << "\"" << k << "\": " << v;
    first = false;
  }
  os << "}\n}\n";
}

void write_error_plot(const std::string& path, const ReplayResult& r, const Dataset& ds) {
  const int W = 1400, H = 560, pad = 60;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Scalar black(0, 0, 0), grey(170, 170, 170), blue(200, 90, 20), red(40, 40, 220), green(60, 160, 60);
  const auto text = [&](const std::string& s, cv::Point p, double scale = 0.5, cv::Scalar c = cv::Scalar(0, 0, 0)) {
    cv::putText(img, s, p, cv::FONT_HERSHEY_SIMPLEX, scale, c, 1, cv::LINE_AA);
  };
  // Left: position error (mm) over time.
  const cv::Rect L(pad, pad, 620, H - 2 * pad);
  cv::rectangle(img, L, black);
  std::vector<std::pair<double, double>> pts;
  double tmin = INFINITY, tmax = -INFINITY, emax = 1.0;
  for (const auto& f : r.frames) {
    const double t = f.timestamp_ns * 1e-9;
    tmin = std::min(tmin, t);
    tmax = std::max(tmax, t);
    if (f.position_error_m) {
      pts.emplace_back(t, 1e3 * *f.position_error_m);
      emax = std::max(emax, 1e3 * *f.position_error_m);
    }
  }
  const double ecap = std::max(1.0, std::min(emax, 5.0 * std::max(1.0, 1e3 * r.summary.position_error_m.p90)));
  if (!(tmax > tmin)) tmax = tmin + 1.0;
  const auto to_L = [&](double t, double e) {
    return cv::Point(L.x + static_cast<int>((t - tmin) / (tmax - tmin) * L.width),
                     L.y + L.height - static_cast<int>(std::min(e, ecap) / ecap * L.height));
  };
  for (int k = 0; k <= 4; ++k) {
    const double e = ecap * k / 4.0;
    const cv::Point p = to_L(tmin, e);
    cv::line(img, p, cv::Point(L.x + L.width, p.y), cv::Scalar(230, 230, 230));
    std::ostringstream s;
    s << std::fixed << std::setprecision(ecap < 10 ? 1 : 0) << e;
    text(s.str(), cv::Point(8, p.y + 4), 0.4);
  }
  // Time axis: seconds since the first frame, at a 1-2-5 step giving 4-10 ticks.
  {
    const double span = tmax - tmin;
    double step = std::pow(10.0, std::floor(std::log10(span / 5.0)));
    for (const double m : {1.0, 2.0, 5.0, 10.0})
      if (span / (m * step) <= 10.0) {
        step *= m;
        break;
      }
    for (double dt = 0.0; dt <= span + 1e-9 * span; dt += step) {
      const cv::Point p = to_L(tmin + dt, 0.0);
      cv::line(img, p, p + cv::Point(0, 5), black);
      std::ostringstream s;
      s << std::fixed << std::setprecision(step < 1.0 ? 1 : 0) << dt;
      const int w = static_cast<int>(4 * s.str().size());
      text(s.str(), p + cv::Point(-w, 20), 0.4);
    }
    text("t [s] since the first frame", cv::Point(L.x + L.width - 200, L.y + L.height + 40), 0.4);
  }
  for (std::size_t k = 1; k < pts.size(); ++k)
    cv::line(img, to_L(pts[k - 1].first, pts[k - 1].second), to_L(pts[k].first, pts[k].second), blue, 1, cv::LINE_AA);
  for (const auto& p : pts) cv::circle(img, to_L(p.first, p.second), 2, blue, cv::FILLED, cv::LINE_AA);
  for (const auto& f : r.frames)
    if (!f.result.ok()) cv::line(img, to_L(f.timestamp_ns * 1e-9, 0), to_L(f.timestamp_ns * 1e-9, ecap * 0.04), red);
  std::ostringstream title;
  title << std::fixed << std::setprecision(1) << "position error [mm] over time [s]  (median "
        << 1e3 * r.summary.position_error_m.median << ", p90 " << 1e3 * r.summary.position_error_m.p90
        << "; red ticks: not localized)";
  text(title.str(), cv::Point(L.x, L.y - 15), 0.45);
  // Right: top view, truth (grey) and estimates (blue), lamps (green).
  const cv::Rect R(L.x + L.width + 80, pad, W - (L.x + L.width + 80) - 30, H - 2 * pad);
  cv::rectangle(img, R, black);
  double xmin = INFINITY, xmax = -INFINITY, ymin = INFINITY, ymax = -INFINITY;
  const auto grow = [&](const Eigen::Vector3d& p) {
    xmin = std::min(xmin, p.x()), xmax = std::max(xmax, p.x()), ymin = std::min(ymin, p.y()), ymax = std::max(ymax, p.y());
  };
  for (const auto& l : ds.leds.lamps) grow(l.position_m);
  for (const auto& g : ds.groundtruth) grow(g.map_from_cam.t);
  for (const auto& f : r.frames)
    if (f.result.ok()) grow(f.result.map_from_cam.t);
  if (!(xmax > xmin)) xmax = xmin + 1;
  if (!(ymax > ymin)) ymax = ymin + 1;
  const double scale = std::min(R.width / (xmax - xmin), R.height / (ymax - ymin)) * 0.9;
  const auto to_R = [&](const Eigen::Vector3d& p) {
    return cv::Point(R.x + R.width / 2 + static_cast<int>((p.x() - 0.5 * (xmin + xmax)) * scale),
                     R.y + R.height / 2 - static_cast<int>((p.y() - 0.5 * (ymin + ymax)) * scale));
  };
  for (const auto& l : ds.leds.lamps) {
    cv::circle(img, to_R(l.position_m), 6, green, 2, cv::LINE_AA);
    text(l.id, to_R(l.position_m) + cv::Point(8, -6), 0.35, green);
  }
  for (std::size_t k = 1; k < ds.groundtruth.size(); ++k)
    cv::line(img, to_R(ds.groundtruth[k - 1].map_from_cam.t), to_R(ds.groundtruth[k].map_from_cam.t), grey, 2, cv::LINE_AA);
  for (const auto& f : r.frames)
    if (f.result.ok()) cv::circle(img, to_R(f.result.map_from_cam.t), 2, blue, cv::FILLED, cv::LINE_AA);
  // Scale bar: the largest 1-2-5 length up to a quarter of the panel.
  {
    double bar = std::pow(10.0, std::floor(std::log10(0.25 * R.width / scale)));
    for (const double m : {5.0, 2.0})
      if (bar * m * scale <= 0.25 * R.width) {
        bar *= m;
        break;
      }
    const cv::Point a(R.x + 15, R.y + R.height - 15), b = a + cv::Point(static_cast<int>(bar * scale), 0);
    cv::line(img, a, b, black, 2);
    std::ostringstream s;
    s << bar << " m";
    text(s.str(), a + cv::Point(0, -8), 0.4);
  }
  text("top view, map x-y: truth (grey), estimates (blue), lamps (green)", cv::Point(R.x, R.y - 15), 0.45);
  if (!cv::imwrite(path, img)) throw std::runtime_error("cannot write " + path);
}

}  // namespace vlcloc
