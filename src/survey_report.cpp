// The survey's report (JSON, text) and its plot from above (OpenCV drawing).
#include <vlcloc/survey.hpp>

#include <vlcloc/json.hpp>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <limits>
#include <sstream>

namespace vlcloc {

std::string_view to_string(LampSurveyStatus s) noexcept {
  switch (s) {
    case LampSurveyStatus::kSurveyed: return "surveyed";
    case LampSurveyStatus::kAnchor: return "anchor";
    case LampSurveyStatus::kTooFewFrames: return "too few frames";
    case LampSurveyStatus::kUnseen: return "unseen";
    case LampSurveyStatus::kFailed: return "failed";
  }
  return "unknown";
}

namespace {

std::string vec3(const Eigen::Vector3d& v) {
  std::ostringstream os;
  os << std::setprecision(10) << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]";
  return os.str();
}

}  // namespace

std::string survey_report_json(const SurveyResult& r, const Dataset& ds) {
  std::ostringstream os;
  os << std::setprecision(10);
  os << "{\n  \"dataset\": " << json_string(ds.root) << ",\n  \"result\": " << json_string(to_string(r.reason))
     << ",\n  \"why\": " << json_string(r.why) << ",\n  \"used_groundtruth\": " << (r.used_groundtruth ? "true" : "false")
     << ",\n  \"frames\": " << r.frames << ",\n  \"frames_used\": " << r.frames_used
     << ",\n  \"rim_rms_px\": " << r.rim_rms_px << ",\n  \"iterations\": " << r.iterations
     << ",\n  \"initial_cost\": " << r.initial_cost << ",\n  \"final_cost\": " << r.final_cost
     << ",\n  \"time_s\": {\"decode\": " << r.decode_s << ", \"fit\": " << r.fit_s << "},\n  \"lamps\": [";
  for (std::size_t j = 0; j < r.lamps.size(); ++j) {
    const LampSurvey& l = r.lamps[j];
    os << (j ? "," : "") << "\n    {\"id\": " << json_string(l.id)
       << ", \"status\": " << json_string(to_string(l.status)) << ", \"why\": " << json_string(l.why)
       << ",\n     \"frames_seen\": " << l.frames.size() << ", \"frames\": [";
    for (std::size_t k = 0; k < l.frames.size(); ++k) os << (k ? ", " : "") << l.frames[k];
    os << "], \"frames_used\": " << l.frames_used << ", \"rim_points_used\": " << l.rim_points_used
       << ", \"rim_rms_px\": " << l.rim_rms_px << ",\n     \"prior_position\": " << vec3(l.prior.position_m)
       << ", \"prior_radius\": " << l.prior.radius_m << ",\n     \"position\": " << vec3(l.surveyed.position_m)
       << ", \"radius\": " << l.surveyed.radius_m << ", \"shift_m\": " << l.shift_m;
    if (l.has_covariance)
      os << ",\n     \"position_sigma_m\": " << vec3(l.position_sigma_m()) << ", \"radius_sigma_m\": " << l.radius_sigma_m;
    else
      os << ",\n     \"position_sigma_m\": null, \"radius_sigma_m\": null";
    os << ",\n     \"code\": {\"map_frequency_hz\": " << l.prior.frequency_hz << ", \"map_duty_cycle\": " << l.prior.duty_cycle
       << ", \"detections\": " << l.code.detections;
    if (l.code.detections > 0)
      os << ", \"frequency_mean_hz\": " << l.code.frequency_mean_hz << ", \"frequency_std_hz\": " << l.code.frequency_std_hz
         << ", \"duty_mean\": " << l.code.duty_mean << ", \"duty_std\": " << l.code.duty_std
         << ", \"frequency_offset\": " << (l.code.frequency_mean_hz - l.prior.frequency_hz) / l.prior.frequency_hz
         << ", \"duty_offset\": " << l.code.duty_mean - l.prior.duty_cycle;
    os << "}}";
  }
  os << "\n  ]\n}\n";
  return os.str();
}

std::string survey_summary_text(const SurveyResult& r) {
  std::ostringstream os;
  os << "survey: " << to_string(r.reason) << " -- " << r.why << "\n";
  os << "frames " << r.frames << ", used " << r.frames_used << (r.used_groundtruth ? " (ground-truth poses)\n" : "\n");
  char buf[320];
  std::snprintf(buf, sizeof buf, "%-8s %-15s %6s %5s %9s %9s %9s %8s %8s %9s %7s\n", "id", "status", "seen", "used",
                "shift_mm", "sigma_mm", "radius_mm", "r_sig_mm", "rms_px", "f_meas_Hz", "d_meas");
  os << buf;
  for (const LampSurvey& l : r.lamps) {
    const double sig = l.has_covariance ? 1e3 * std::sqrt(std::max(0.0, l.position_covariance.trace())) : 0.0;
    std::snprintf(buf, sizeof buf, "%-8s %-15s %6zu %5d %9.1f %9.2f %9.2f %8.2f %8.3f %9.1f %7.3f\n", l.id.c_str(),
                  std::string(to_string(l.status)).c_str(), l.frames.size(), l.frames_used, 1e3 * l.shift_m, sig,
                  1e3 * l.surveyed.radius_m, 1e3 * l.radius_sigma_m, l.rim_rms_px, l.code.frequency_mean_hz,
                  l.code.duty_mean);
    os << buf;
  }
  return os.str();
}

void write_survey_plot(const std::string& path, const SurveyResult& r) {
  const int W = 900, H = 760, pad = 60;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  const auto grow = [&](const Eigen::Vector3d& p) {
    x0 = std::min(x0, p.x()), x1 = std::max(x1, p.x()), y0 = std::min(y0, p.y()), y1 = std::max(y1, p.y());
  };
  for (const LampSurvey& l : r.lamps) grow(l.prior.position_m), grow(l.surveyed.position_m);
  for (const auto& p : r.poses)
    if (p) grow(p->t);
  if (!(x1 >= x0)) x0 = y0 = -1.0, x1 = y1 = 1.0;
  const double span = std::max({x1 - x0, y1 - y0, 0.5}) * 1.1;
  const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
  const double s = (std::min(W, H) - 2 * pad) / span;
  const auto to_px = [&](double x, double y) {
    return cv::Point2d(W / 2.0 + (x - cx) * s, H / 2.0 + 20 - (y - cy) * s);  // map +y up on the page
  };
  const auto ipt = [](cv::Point2d p) { return cv::Point(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y))); };
  const cv::Scalar black(0, 0, 0), grey(160, 160, 160), blue(200, 90, 20), red(40, 40, 220), green(50, 150, 50);
  const auto text = [&](const std::string& t, cv::Point p, double scale = 0.45, cv::Scalar c = cv::Scalar(0, 0, 0)) {
    cv::putText(img, t, p, cv::FONT_HERSHEY_SIMPLEX, scale, c, 1, cv::LINE_AA);
  };
  // Camera path.
  cv::Point prev(-1, -1);
  for (const auto& p : r.poses) {
    if (!p) {
      prev = cv::Point(-1, -1);
      continue;
    }
    const cv::Point q = ipt(to_px(p->t.x(), p->t.y()));
    if (prev.x >= 0) cv::line(img, prev, q, cv::Scalar(220, 200, 180), 1, cv::LINE_AA);
    prev = q;
  }
  for (const LampSurvey& l : r.lamps) {
    const cv::Point2d a = to_px(l.prior.position_m.x(), l.prior.position_m.y());
    const Eigen::Vector3d shift = l.surveyed.position_m - l.prior.position_m;
    const cv::Point2d b = to_px(l.prior.position_m.x() + 10.0 * shift.x(), l.prior.position_m.y() + 10.0 * shift.y());
    cv::circle(img, ipt(a), std::max(3, static_cast<int>(l.prior.radius_m * s)), grey, 1, cv::LINE_AA);
    const bool moved = l.status == LampSurveyStatus::kSurveyed;
    const cv::Scalar c = moved ? green : (l.status == LampSurveyStatus::kAnchor ? blue : red);
    if (moved) cv::line(img, ipt(a), ipt(b), c, 1, cv::LINE_AA);
    cv::circle(img, ipt(b), 3, c, cv::FILLED, cv::LINE_AA);
    if (l.has_covariance) {
      // 1 sigma ellipse of the horizontal position, 100x.
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(l.position_covariance.topLeftCorner<2, 2>());
      const Eigen::Vector2d ev = es.eigenvalues().cwiseMax(0.0).cwiseSqrt() * 100.0 * s;
      const double ang = std::atan2(es.eigenvectors()(1, 1), es.eigenvectors()(0, 1));
      cv::ellipse(img, ipt(b), cv::Size(std::max(1, static_cast<int>(ev[1])), std::max(1, static_cast<int>(ev[0]))),
                  -ang * 180.0 / kPi, 0, 360, c, 1, cv::LINE_AA);
    }
    text(l.id, ipt(a) + cv::Point(6, -6), 0.4, black);
  }
  text("survey from above (map x right, y up): grey = prior lamp, dot = surveyed (shift drawn 10x),", cv::Point(10, 20));
  text("ellipse = 1 sigma (100x); green surveyed, blue anchor, red left as prior; line = camera path", cv::Point(10, 40));
  const double bar_m = std::pow(10.0, std::floor(std::log10(span / 4.0)));
  const cv::Point b0(pad, H - 25), b1(pad + static_cast<int>(bar_m * s), H - 25);
  cv::line(img, b0, b1, black, 2);
  std::ostringstream bl;
  bl << bar_m << " m";
  text(bl.str(), b1 + cv::Point(8, 5));
  bool ok = false;
  try {
    ok = cv::imwrite(path, img);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) throw DatasetError(path, 0, "plot", "cannot write the PNG");
}

}  // namespace vlcloc
