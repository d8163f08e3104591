// Line-profile model of a PWM lamp under a rolling shutter and its
// Levenberg-Marquardt fit (docs/decoding.md, "Stripe features").
//
// Line k integrates the lamp's square wave (on for the first `duty` of each
// cycle) over its exposure; in cycles that is the window [c_k, c_k + w] with
// c_k = k / P + phase and w = E / P (E = exposure in lines). The mean of the
// window has the closed form (I(c + w) - I(c)) / w with the on-time integral
// I(c) = floor(c) duty + min(frac(c), duty). The profile is
//   y_k = offset + amplitude * that mean, clipped at the saturation level.
// Fitting the box-smoothed model (instead of thresholding the profile) is what
// undoes the exposure smoothing of the duty cycle.
#include <vlcloc/decoder.hpp>

#include "pwm_on_time.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <utility>
#include <vector>

namespace vlcloc {
namespace {

// The square wave's value and derivatives (in the window start c0, the window
// width w1 and the duty) averaged over an exposure window.
struct Smoothed {
  double g, dc, dw1, dduty;
};

// The square wave averaged over the exposure window [c0, c0 + w1]:
// (I(c0 + w1) - I(c0)) / w1 with the on-time integral I (pwm_on_time.hpp), and its
// derivatives; piecewise linear in c0, continuous as long as w1 > 0.
inline Smoothed box_square(double c0, double w1, double duty) noexcept {
  c0 -= std::floor(c0);
  const double c1 = c0 + w1;
  const double n0 = std::floor(c0), f0 = c0 - n0, n1 = std::floor(c1), f1 = c1 - n1;
  const double I0 = detail::pwm_on_time(c0, duty), I1 = detail::pwm_on_time(c1, duty);
  const double on0 = f0 < duty ? 1.0 : 0.0, on1 = f1 < duty ? 1.0 : 0.0;
  const double dI0 = n0 + (f0 > duty ? 1.0 : 0.0), dI1 = n1 + (f1 > duty ? 1.0 : 0.0);
  Smoothed s;
  s.g = (I1 - I0) / w1;
  s.dc = (on1 - on0) / w1;
  s.dw1 = (on1 - s.g) / w1;
  s.dduty = (dI1 - dI0) / w1;
  return s;
}

// Parameters: P (period, lines), phi (cycles at local line 0), duty, amplitude,
// offset, exposure (lines, when fitted), blur sigma (lines, when fitted).
constexpr int kParams = 7;
using Params = std::array<double, kParams>;
using Jacobian = Eigen::Matrix<double, Eigen::Dynamic, kParams>;

// Discrete Gaussian over whole lines (what an ISP's blur does to the read-out
// lines), normalised, and its derivative in sigma. r = 0 below 0.05 lines.
struct LineKernel {
  int r = 0;
  std::vector<double> w, dw;  // index j + r, j = -r..r
  explicit LineKernel(double sigma) { set(sigma); }
  // Rebuilt in place (the fit re-evaluates thousands of times: no allocation once
  // the vectors are large enough).
  void set(double sigma) {
    r = 0;
    if (!(sigma > 0.05)) {
      w.assign(1, 1.0);
      dw.assign(1, 0.0);
      return;
    }
    r = static_cast<int>(std::ceil(3.5 * sigma));
    w.resize(2 * r + 1);
    dw.resize(2 * r + 1);
    double z = 0.0, m2 = 0.0;
    for (int j = -r; j <= r; ++j) {
      w[j + r] = std::exp(-0.5 * j * j / (sigma * sigma));
      z += w[j + r];
    }
    for (int j = -r; j <= r; ++j) {
      w[j + r] /= z;
      m2 += w[j + r] * j * j;
    }
    // d/dsigma of exp(-j^2 / 2 s^2) / Z: w_j (j^2 - E[j^2]) / s^3.
    for (int j = -r; j <= r; ++j) dw[j + r] = w[j + r] * (j * j - m2) / (sigma * sigma * sigma);
  }
};

struct Problem {
  const std::vector<double>& y;
  double known_exposure = 0.0;  // lines; < 0: the exposure is fitted (p[5])
  double clip = 0.0;            // > 0: model clipped at this level
  double sigma = 0.0;           // lines; discrete Gaussian blur across lines (fixed, or the prior's centre)
  double off_level = -1.0;      // >= 0: prior on the offset (the lamp's off level = ambient)
  double off_weight = 0.0;      // weight of that prior, in samples
  // Blur fitted (p[6]) with a Gaussian prior centred on `sigma`: the stripes'
  // harmonics measure it when they are visible, the prior holds it when only the
  // fundamental is left (then blur and duty trade off).
  bool blur_free = false;
  double blur_weight = 0.0;
  double blur_prior_var = 0.0;  // lines^2: the prior's variance (its information is 1 / that)
  // Hypothesis "the lamp of this code" (test_stripe_hypothesis): Gaussian priors on
  // the period and the duty, weights in cost units (residual variance / tolerance^2).
  double code_period = 0.0, code_period_weight = 0.0;
  double code_duty = 0.0, code_duty_weight = 0.0;
  // Scratch of evaluate() and sse(), reused across the fit's evaluations (a Problem
  // lives inside one fit call: never shared between threads). The kernel is rebuilt
  // only when the blur changes (never, when it is not fitted).
  mutable LineKernel kernel_{0.0};
  mutable double kernel_sigma_ = 0.0;
  mutable std::vector<double> b_{}, gb_{}, m_{};
  const LineKernel& kernel(double s) const {
    if (!(s == kernel_sigma_)) {
      kernel_.set(s);
      kernel_sigma_ = s;
    }
    return kernel_;
  }

  // The exposure window never shrinks below half a line so that the model stays
  // continuous in the phase (shorter exposures are modelled as half a line).
  double smoothing(const Params& p) const noexcept {
    return std::max(0.5, known_exposure >= 0.0 ? known_exposure : p[5]);
  }
  double blur_sigma(const Params& p) const noexcept { return std::max(0.0, blur_free ? p[6] : sigma); }
  // Exposure-smoothed square wave at (possibly negative) local line i, unclipped,
  // and (when J != nullptr) its gradient in parameters 0-5.
  double base(const Params& p, int i, double* J) const noexcept {
    const double P = p[0], E = smoothing(p);
    const double c = i / P + p[1];
    const Smoothed t = box_square(c, E / P, p[2]);
    if (J) {
      const double dcdP = -i / (P * P);
      J[0] = p[3] * (t.dc * dcdP - t.dw1 * E / (P * P));
      J[1] = p[3] * t.dc;
      J[2] = p[3] * t.dduty;
      J[3] = t.g;
      J[4] = 1.0;
      J[5] = known_exposure >= 0.0 || p[5] < 0.1 ? 0.0 : p[3] * t.dw1 / P;
    }
    return p[4] + p[3] * t.g;
  }
  // The model of every line (then blurred across lines, then clipped) and its Jacobian.
  void evaluate(const Params& p, std::vector<double>& m, Jacobian* J) const {
    const int n = static_cast<int>(y.size());
    const LineKernel& k = kernel(blur_sigma(p));
    const int r = k.r, nb = n + 2 * r;
    std::vector<double>& b = b_;
    std::vector<double>& gb = gb_;
    b.resize(nb);
    if (J) gb.resize(static_cast<std::size_t>(nb) * 6);
    for (int i = 0; i < nb; ++i) b[i] = base(p, i - r, J ? &gb[static_cast<std::size_t>(i) * 6] : nullptr);
    m.resize(n);
    if (J) J->resize(n, kParams);
    for (int i = 0; i < n; ++i) {
      double v = 0.0;
      for (int j = -r; j <= r; ++j) v += k.w[j + r] * b[i - j + r];
      const bool clipped = clip > 0.0 && v > clip;
      m[i] = clipped ? clip : v;
      if (!J) continue;
      // Row i summed in a local array (the same sums in the same order as into
      // the column-major J), written once.
      double acc[kParams] = {};
      if (!clipped)
        for (int j = -r; j <= r; ++j) {
          const double w = k.w[j + r];
          const double* g = &gb[static_cast<std::size_t>(i - j + r) * 6];
          for (int q = 0; q < 6; ++q) acc[q] += w * g[q];
          if (blur_free && r > 0) acc[6] += k.dw[j + r] * b[i - j + r];
        }
      for (int q = 0; q < kParams; ++q) (*J)(i, q) = acc[q];
    }
  }
  double sse(const Params& p) const {
    evaluate(p, m_, nullptr);
    return cost_of(p, m_);
  }
  // The cost at p given the model m of every line at p (what sse() sums).
  double cost_of(const Params& p, const std::vector<double>& m) const {
    double s = 0.0;
    for (std::size_t i = 0; i < y.size(); ++i) s += (y[i] - m[i]) * (y[i] - m[i]);
    if (off_level >= 0.0) s += off_weight * (p[4] - off_level) * (p[4] - off_level);
    if (blur_free) s += blur_weight * (p[6] - sigma) * (p[6] - sigma);
    s += code_period_weight * (p[0] - code_period) * (p[0] - code_period);
    s += code_duty_weight * (p[2] - code_duty) * (p[2] - code_duty);
    return s;
  }
  void clamp(Params& p) const noexcept {
    const double n = static_cast<double>(y.size());
    p[0] = std::clamp(p[0], 1.2, 20.0 * n + 2.0);
    p[1] -= std::floor(p[1]);
    p[2] = std::clamp(p[2], 0.01, 0.99);
    p[3] = std::max(p[3], 1e-9);
    if (known_exposure >= 0.0)
      p[5] = 0.0;
    else
      p[5] = std::clamp(p[5], 0.0, std::max(0.0, 0.95 * p[0]));
    // Below 0.06 lines the kernel is a single line: the derivative would vanish.
    p[6] = blur_free ? std::clamp(p[6], 0.06, std::max(0.06, 0.4 * p[0])) : sigma;
  }
};

// Levenberg-Marquardt with the analytic Jacobian (the model is piecewise smooth in
// the parameters as long as both windows are non-zero).
double levenberg_marquardt(const Problem& pr, Params& p, int max_iter) {
  const int n = static_cast<int>(pr.y.size());
  pr.clamp(p);
  double lambda = 1e-3;
  std::vector<double> m0(n);
  Jacobian J(n, kParams);
  Eigen::VectorXd r(n);
  // The start's model gives its cost too (the same sum sse() would compute again).
  pr.evaluate(p, m0, &J);
  double cost = pr.cost_of(p, m0);
  for (int it = 0; it < max_iter; ++it) {
    if (it > 0) pr.evaluate(p, m0, &J);
    for (int i = 0; i < n; ++i) r(i) = pr.y[i] - m0[i];
    Eigen::Matrix<double, kParams, kParams> JtJ = J.transpose() * J;
    Eigen::Matrix<double, kParams, 1> g = J.transpose() * r;
    if (pr.off_level >= 0.0) {
      JtJ(4, 4) += pr.off_weight;
      g(4) += pr.off_weight * (pr.off_level - p[4]);
    }
    if (pr.blur_free) {
      JtJ(6, 6) += pr.blur_weight;
      g(6) += pr.blur_weight * (pr.sigma - p[6]);
    }
    JtJ(0, 0) += pr.code_period_weight;
    g(0) += pr.code_period_weight * (pr.code_period - p[0]);
    JtJ(2, 2) += pr.code_duty_weight;
    g(2) += pr.code_duty_weight * (pr.code_duty - p[2]);
    bool improved = false;
    for (int tries = 0; tries < 8; ++tries) {
      Eigen::Matrix<double, kParams, kParams> A = JtJ;
      for (int j = 0; j < kParams; ++j) A(j, j) += lambda * JtJ(j, j) + 1e-12;
      const Eigen::Matrix<double, kParams, 1> dx = A.ldlt().solve(g);
      if (!dx.allFinite()) break;
      Params q = p;
      for (int j = 0; j < kParams; ++j) q[j] += dx(j);
      pr.clamp(q);
      const double c = pr.sse(q);
      if (c < cost) {
        const double rel = (cost - c) / std::max(cost, 1e-300);
        p = q;
        cost = c;
        lambda = std::max(lambda * 0.3, 1e-9);
        improved = true;
        if (rel < 1e-7) return cost;
        break;
      }
      lambda *= 10.0;
    }
    if (!improved) break;
  }
  return cost;
}

// Standard errors at the solution p: covariance = H^-1 over the parameters the
// problem fits, H = J^T J / s^2 + the priors' information (s^2 = SSE without the
// priors / (n - fitted parameters); the offset's prior counts as off_weight
// samples, the blur's as 1 / its variance). With the blur free around its prior
// this carries the blur-duty trade-off of a profile smoothed to its fundamental
// (a ridge the data do not see, only the prior) into duty_sigma.
void fit_uncertainty(const Problem& pr, const Params& p, StripeFit& out) {
  const int n = static_cast<int>(pr.y.size());
  std::vector<double> m;
  Jacobian J(n, kParams);
  pr.evaluate(p, m, &J);
  double sse = 0.0;
  for (int i = 0; i < n; ++i) sse += (pr.y[i] - m[i]) * (pr.y[i] - m[i]);
  int fitted = 0;
  for (int q = 0; q < kParams; ++q) fitted += J.col(q).squaredNorm() > 0.0 || (q == 6 && pr.blur_free);
  if (n - fitted < 1) return;
  // Floor: a noise-free profile still has the 8-bit quantisation (1/12 of a grey level^2).
  const double s2 = std::max(sse / (n - fitted), 1.0 / 12.0);
  Eigen::Matrix<double, kParams, kParams> H = J.transpose() * J / s2;
  if (pr.off_level >= 0.0) H(4, 4) += pr.off_weight / s2;
  if (pr.blur_free && pr.blur_prior_var > 0.0) H(6, 6) += 1.0 / pr.blur_prior_var;
  // Parameters not fitted (known exposure, fixed blur) have a zero column.
  std::array<int, kParams> idx{};
  int k = 0, ip = -1, id = -1;
  for (int q = 0; q < kParams; ++q)
    if (H(q, q) > 0.0) {
      if (q == 0) ip = k;
      if (q == 2) id = k;
      idx[k++] = q;
    }
  if (ip < 0 || id < 0) return;
  Eigen::MatrixXd Hs(k, k);
  for (int a = 0; a < k; ++a)
    for (int b = 0; b < k; ++b) Hs(a, b) = H(idx[a], idx[b]);
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(Hs);
  if (ldlt.info() != Eigen::Success) return;
  const Eigen::MatrixXd C = ldlt.solve(Eigen::MatrixXd::Identity(k, k));
  if (!C.allFinite() || !(C(ip, ip) > 0.0) || !(C(id, id) > 0.0)) return;
  out.period_sigma_lines = std::sqrt(C(ip, ip));
  out.duty_sigma = std::sqrt(C(id, id));
  out.period_duty_correlation = std::clamp(C(ip, id) / (out.period_sigma_lines * out.duty_sigma), -1.0, 1.0);
  for (int a = 0; a < k; ++a)
    if (idx[a] == 6 && C(a, a) > 0.0) out.blur_sigma_se_lines = std::sqrt(C(a, a));
}

// Mean, range and total sum of squares of a line profile; !ok when a value is not
// finite (kInvalidInput) or the profile is flat (kDegenerateGeometry: nothing to fit).
struct ProfileStats {
  Reason reason = Reason::kInvalidInput;
  const char* why = "the profile is empty";
  double mean = 0.0, lo = 0.0, hi = 0.0, sst = 0.0;
  bool ok() const noexcept { return reason == Reason::kOk; }
};
ProfileStats profile_stats(const std::vector<double>& y) noexcept {
  ProfileStats st;
  if (y.empty()) return st;
  st.lo = st.hi = y[0];
  for (double v : y) {
    if (!is_finite(v)) {
      st.why = "the profile holds a value that is not finite";
      return st;
    }
    st.mean += v;
    st.lo = std::min(st.lo, v);
    st.hi = std::max(st.hi, v);
  }
  st.mean /= static_cast<double>(y.size());
  for (double v : y) st.sst += (v - st.mean) * (v - st.mean);
  const bool flat = !(st.hi > st.lo && st.sst > 0.0);
  st.reason = flat ? Reason::kDegenerateGeometry : Reason::kOk;
  st.why = flat ? "the profile is flat: no stripes to fit" : "";
  return st;
}

// A failed fit's outcome: its reason and the sentence that says why.
template <typename Result>
Result failed(Result out, Reason reason, const char* why) {
  out.reason = reason;
  out.why = why;
  return out;
}

// The fitted model's fields of `out` from the parameters p of problem pr (phase
// referred to absolute line 0 instead of the profile's first line).
void set_model(StripeFit& out, const Problem& pr, const Params& p, double first_line) noexcept {
  out.period_lines = p[0];
  const double phase = p[1] - first_line / p[0];
  out.phase = phase - std::floor(phase);
  out.duty = p[2];
  out.amplitude = p[3];
  out.offset = p[4];
  out.exposure_lines = pr.smoothing(p);
  out.blur_sigma_lines = pr.blur_sigma(p);
}

// Sum of squared residuals of the model at p, without the priors.
double residual_sse(const Problem& pr, const Params& p) {
  std::vector<double> m;
  pr.evaluate(p, m, nullptr);
  double s = 0.0;
  for (std::size_t i = 0; i < pr.y.size(); ++i) s += (pr.y[i] - m[i]) * (pr.y[i] - m[i]);
  return s;
}

// A periodogram peak: period (lines), power and the fundamental's complex amplitude.
struct Peak {
  double P, power;
  std::complex<double> z;
};

// The strongest local maxima (at most two) of the periodogram of the detrended
// profile (y minus its mean `mean` and its linear trend).
std::vector<Peak> periodogram_peaks(const std::vector<double>& y, double mean) {
  const int n = static_cast<int>(y.size());
  // Linear trend removed before the periodogram so that a brightness gradient
  // across the lamp does not look like a long period.
  double sx = 0.0, sxx = 0.0, sxy = 0.0;
  for (int i = 0; i < n; ++i) {
    const double x = i - 0.5 * (n - 1);
    sxx += x * x;
    sxy += x * (y[i] - mean);
  }
  (void)sx;
  const double slope = sxx > 0.0 ? sxy / sxx : 0.0;
  std::vector<double> d(n);
  for (int i = 0; i < n; ++i) d[i] = y[i] - mean - slope * (i - 0.5 * (n - 1));

  // Periodogram on a geometric grid of periods (2 lines .. 2 x profile length).
  std::vector<Peak> grid;
  for (double P = 2.0; P <= 2.0 * n; P *= 1.03) {
    const std::complex<double> step = std::polar(1.0, -2.0 * kPi / P);
    std::complex<double> e(1.0, 0.0), z(0.0, 0.0);
    for (int i = 0; i < n; ++i) {
      z += d[i] * e;
      e *= step;
    }
    grid.push_back({P, std::norm(z), z});
  }
  // Local maxima, strongest first; at most two starts.
  std::vector<Peak> peaks;
  for (std::size_t k = 0; k < grid.size(); ++k) {
    const bool left = k == 0 || grid[k].power >= grid[k - 1].power;
    const bool right = k + 1 == grid.size() || grid[k].power >= grid[k + 1].power;
    if (left && right) peaks.push_back(grid[k]);
  }
  std::sort(peaks.begin(), peaks.end(), [](const Peak& a, const Peak& b) { return a.power > b.power; });
  if (peaks.size() > 2) peaks.resize(2);
  return peaks;
}

// The LM start from periodogram peak pk for the problem q: its period, the phase
// of its fundamental, and (exposure known) the duty its fundamental implies.
Params start_from_peak(const Problem& q, const Peak& pk, double duty0, const ProfileStats& st, int n) {
  Params p{};
  p[0] = pk.P;
  p[2] = duty0;
  p[4] = q.off_level >= 0.0 ? q.off_level : st.lo;
  p[3] = st.hi - p[4] > 0.0 ? st.hi - p[4] : st.hi - st.lo;
  p[5] = q.known_exposure >= 0.0 ? 0.0 : std::min(1.0, 0.5 * pk.P);
  p[6] = q.sigma;
  const double w = q.smoothing(p) / pk.P;
  if (q.known_exposure >= 0.0 && st.mean - p[4] > 0.0) {
    // Duty from the fundamental: a square wave of amplitude A and duty d has mean
    // A d above its off level and fundamental amplitude (2 A / pi) sin(pi d), so
    // a1 / mean = 2 sin(pi d) / (pi d) (decreasing in d), times what the exposure
    // box (|sinc w|) and the line blur (exp(-2 pi^2 sigma^2 / P^2)) leave of it.
    // When the harmonics are gone the fit cannot leave the basin of its start
    // (a min(duty, 1 - duty)-like mirror fits nearly as well), and the mean-range
    // guess `duty0` says little about a near-sinusoid.
    const double a1 = 2.0 * std::abs(pk.z) / n;
    const double sw = std::abs(std::sin(kPi * w) / (kPi * w));
    const double att = sw * std::exp(-2.0 * kPi * kPi * q.sigma * q.sigma / (pk.P * pk.P));
    const double target = att > 1e-3 ? a1 / ((st.mean - p[4]) * att) : 0.0;
    if (target > 0.0) {
      double d_lo = 0.01, d_hi = 0.99;  // 2 sin(pi d) / (pi d) from ~2 to ~0
      for (int it = 0; it < 40; ++it) {
        const double dm = 0.5 * (d_lo + d_hi);
        (2.0 * std::sin(kPi * dm) / (kPi * dm) > target ? d_lo : d_hi) = dm;
      }
      p[2] = 0.5 * (d_lo + d_hi);
      p[3] = (st.mean - p[4]) / p[2];
    }
  }
  // Fundamental of the on-for-duty square wave at c = i/P + phi + w/2:
  // arg Z = 2 pi (phi + w/2) - pi duty, plus pi where the exposure box's
  // sinc(w) is negative (an exposure of 1-2, 3-4, ... periods inverts the
  // fundamental: long exposures on fast column readouts).
  const double flip = std::sin(kPi * w) < 0.0 ? 0.5 : 0.0;
  p[1] = (std::arg(pk.z) + kPi * p[2]) / (2.0 * kPi) - 0.5 * w + flip;
  return p;
}

}  // namespace

StripeFit fit_stripe_profile(const std::vector<double>& y, double first_line, double exposure_lines,
                             double clip_level, double blur_sigma_lines, double off_level,
                             double blur_prior_sigma_lines) {
  StripeFit out;
  const int n = static_cast<int>(y.size());
  if (n < 6 || !is_finite(first_line))
    return failed(std::move(out), Reason::kInvalidInput, "fewer than 6 lines, or the first line is not finite");
  const ProfileStats st = profile_stats(y);
  if (!st.ok()) return failed(std::move(out), st.reason, st.why);
  const double mean = st.mean, lo = st.lo, hi = st.hi, sst = st.sst;

  const std::vector<Peak> peaks = periodogram_peaks(y, mean);
  if (peaks.empty()) return failed(std::move(out), Reason::kDegenerateGeometry, "no period in the profile's spectrum");

  Problem pr{y, exposure_lines > 0.0 ? exposure_lines : -1.0, clip_level,
             blur_sigma_lines > 0.0 && is_finite(blur_sigma_lines) ? std::min(blur_sigma_lines, 20.0) : 0.0,
             // When the stripes are smoothed into a near-sinusoid, (duty, offset) and
             // (1 - duty, lower offset) fit alike; the off level (ambient) decides.
             off_level >= 0.0 && is_finite(off_level) ? off_level : -1.0, 0.25 * n};
  const double duty0 = std::clamp((mean - lo) / (hi - lo), 0.1, 0.9);
  // LM from the periodogram peaks for the problem `q`; returns the lowest cost.
  const auto fit_from_peaks = [&](const Problem& q, Params& best) {
    double best_cost = -1.0;
    for (const Peak& pk : peaks) {
      if (pk.power < 0.5 * peaks.front().power) break;
      Params p = start_from_peak(q, pk, duty0, st, n);
      const double c = levenberg_marquardt(q, p, 30);
      if (best_cost < 0.0 || c < best_cost) {
        best_cost = c;
        best = p;
      }
    }
    return best_cost;
  };
  Params best{};
  double best_cost = fit_from_peaks(pr, best);
  if (best_cost < 0.0) return failed(std::move(out), Reason::kNotConverged, "no start of the fit converged");
  const Problem* used = &pr;
  Problem pb = pr;
  if (blur_prior_sigma_lines > 0.0 && is_finite(blur_prior_sigma_lines) && pr.known_exposure >= 0.0) {
    // Blur free around its prior (the exposure known). A square wave fitted with too
    // much blur settles on a narrow, tall pulse (a local minimum the blur alone
    // cannot leave), so the fit also starts from sharp stripes, and the free fit
    // starts from whichever of the two is better after the prior. Prior weight =
    // residual variance of the better fit / prior variance: the prior counts as one
    // line's worth of evidence about the blur.
    Problem ps = pr;
    ps.sigma = 0.0;
    Params sharp{};
    const double sharp_cost = fit_from_peaks(ps, sharp);
    const double s2 = std::max(std::min(best_cost, sharp_cost >= 0.0 ? sharp_cost : best_cost) / n,
                               1e-6 * (hi - lo) * (hi - lo));
    const double sd = blur_prior_sigma_lines;
    pb.blur_free = true;
    pb.blur_weight = s2 / (sd * sd);
    pb.blur_prior_var = sd * sd;
    Params q = best;
    q[6] = pr.sigma;
    if (sharp_cost >= 0.0 && sharp_cost + pb.blur_weight * pr.sigma * pr.sigma < best_cost) {
      q = sharp;
      q[6] = 0.0;
    }
    const double c = levenberg_marquardt(pb, q, 30);
    best = q;
    best_cost = c - pb.blur_weight * (q[6] - pb.sigma) * (q[6] - pb.sigma);
    used = &pb;
  }
  out.reason = Reason::kOk;
  set_model(out, *used, best, first_line);
  out.r2 = std::clamp(1.0 - best_cost / sst, 0.0, 1.0);
  fit_uncertainty(*used, best, out);
  return out;
}

StripeFit refit_stripe_profile(const std::vector<double>& y, double first_line, double exposure_lines,
                               double clip_level, double off_level, const StripeFit& previous) {
  StripeFit out;
  const int n = static_cast<int>(y.size());
  if (n < 6 || !is_finite(first_line) || !previous.ok() || !(previous.period_lines > 1.2))
    return failed(std::move(out), Reason::kInvalidInput,
                  "fewer than 6 lines, a non-finite first line or no previous fit");
  const ProfileStats st = profile_stats(y);
  if (!st.ok()) return failed(std::move(out), st.reason, st.why);
  const double mean = st.mean, lo = st.lo, hi = st.hi, sst = st.sst;
  // The lamp's code (period, duty) and the blur carry over from the previous frame;
  // its phase does not (free-running driver, unknown frame interval): the phase of
  // the fundamental at the previous period starts the single LM run.
  const double P = previous.period_lines;
  const std::complex<double> step = std::polar(1.0, -2.0 * kPi / P);
  std::complex<double> e(1.0, 0.0), z(0.0, 0.0);
  for (int i = 0; i < n; ++i) {
    z += (y[i] - mean) * e;
    e *= step;
  }
  Problem pr{y, exposure_lines > 0.0 ? exposure_lines : -1.0, clip_level,
             is_finite(previous.blur_sigma_lines) ? std::clamp(previous.blur_sigma_lines, 0.0, 20.0) : 0.0,
             off_level >= 0.0 && is_finite(off_level) ? off_level : -1.0, 0.25 * n};
  Params p{};
  p[0] = P;
  p[2] = std::clamp(previous.duty, 0.01, 0.99);
  p[4] = pr.off_level >= 0.0 ? pr.off_level : lo;
  p[3] = hi - p[4] > 0.0 ? hi - p[4] : hi - lo;
  p[5] = pr.known_exposure >= 0.0 ? 0.0 : std::max(0.0, previous.exposure_lines);
  p[6] = pr.sigma;
  const double w = pr.smoothing(p) / P;
  p[1] = (std::arg(z) + kPi * p[2]) / (2.0 * kPi) - 0.5 * w + (std::sin(kPi * w) < 0.0 ? 0.5 : 0.0);  // as above
  const double cost = levenberg_marquardt(pr, p, 30);
  out.reason = Reason::kOk;
  set_model(out, pr, p, first_line);
  out.r2 = std::clamp(1.0 - (cost - (pr.off_level >= 0.0 ? pr.off_weight * (p[4] - pr.off_level) * (p[4] - pr.off_level) : 0.0)) / sst, 0.0, 1.0);
  fit_uncertainty(pr, p, out);
  // The blur is held at the previous frame's value here, so this fit cannot see the
  // blur-duty trade-off; the previous fit's duty uncertainty carries over.
  out.duty_sigma = std::max(out.duty_sigma, previous.duty_sigma);
  return out;
}

StripeHypothesis test_stripe_hypothesis(const std::vector<double>& y, double first_line, double exposure_lines,
                                        double clip_level, double off_level, double blur_sigma_lines,
                                        double blur_prior_sigma_lines, const StripeFit& fitted, const StripeCode& code) {
  StripeHypothesis out;
  const int n = static_cast<int>(y.size());
  if (n < 6 || !is_finite(first_line) || !fitted.ok() || !(fitted.period_lines > 1.2))
    return failed(std::move(out), Reason::kInvalidInput, "fewer than 6 lines, a non-finite first line or no free fit");
  if (!(code.period_lines > 1.2) || !(code.period_tolerance_lines > 0.0) || !(code.duty > 0.0 && code.duty < 1.0) ||
      !(code.duty_tolerance > 0.0) || !is_finite(code.period_lines + code.period_tolerance_lines + code.duty_tolerance))
    return failed(std::move(out), Reason::kInvalidInput, "the code's period, duty or tolerances are out of range");
  const ProfileStats st = profile_stats(y);
  if (!st.ok()) return failed(std::move(out), Reason::kInvalidInput, st.why);
  // The free fit's problem, as fit_stripe_profile (or refit_stripe_profile, blur
  // held) posed it.
  Problem pr{y, exposure_lines > 0.0 ? exposure_lines : -1.0, clip_level,
             blur_sigma_lines > 0.0 && is_finite(blur_sigma_lines) ? std::min(blur_sigma_lines, 20.0) : 0.0,
             off_level >= 0.0 && is_finite(off_level) ? off_level : -1.0, 0.25 * n};
  Params free{};
  free[0] = fitted.period_lines;
  free[1] = fitted.phase + first_line / fitted.period_lines;
  free[2] = fitted.duty;
  free[3] = fitted.amplitude;
  free[4] = fitted.offset;
  free[5] = pr.known_exposure >= 0.0 ? 0.0 : fitted.exposure_lines;
  free[6] = fitted.blur_sigma_lines;
  for (double v : free)
    if (!is_finite(v)) return failed(std::move(out), Reason::kInvalidInput, "the free fit's parameters are not finite");
  pr.clamp(free);
  // Residual variance of the free fit (as fit_uncertainty: the parameters it fits,
  // the 8-bit quantisation as a floor): the unit of every weight and of the distance.
  const bool blur_free = blur_prior_sigma_lines > 0.0 && is_finite(blur_prior_sigma_lines) && pr.known_exposure >= 0.0;
  const int fitted_params = 5 + (pr.known_exposure < 0.0) + blur_free;
  if (n - fitted_params < 1)
    return failed(std::move(out), Reason::kInvalidInput, "fewer lines than the fit has parameters");
  const double s2 = std::max(residual_sse(pr, free) / (n - fitted_params), 1.0 / 12.0);
  if (blur_free) {
    pr.blur_free = true;
    pr.blur_weight = s2 / (blur_prior_sigma_lines * blur_prior_sigma_lines);
    pr.blur_prior_var = blur_prior_sigma_lines * blur_prior_sigma_lines;
  }
  // The free minimum under exactly this cost (a few steps from `fitted`).
  double free_cost = levenberg_marquardt(pr, free, 10);
  Problem ph = pr;
  ph.code_period = code.period_lines;
  ph.code_period_weight = s2 / (code.period_tolerance_lines * code.period_tolerance_lines);
  ph.code_duty = code.duty;
  ph.code_duty_weight = s2 / (code.duty_tolerance * code.duty_tolerance);
  // Starts: the free fit moved onto the code's duty (the same mean level above the
  // offset, the same on-interval centre), its blur, the prior's blur and sharp
  // stripes (blur and duty trade off along a curved valley with more than one basin).
  Params best{};
  double best_cost = -1.0;
  const double blurs[3] = {free[6], pr.sigma, 0.0};
  for (int k = 0; k < (pr.blur_free ? 3 : 1); ++k) {
    Params q = free;
    q[2] = code.duty;
    q[3] = free[3] * free[2] / code.duty;
    q[1] = free[1] + 0.5 * (free[2] - code.duty);
    q[6] = blurs[k];
    const double c = levenberg_marquardt(ph, q, 30);
    if (best_cost < 0.0 || c < best_cost) {
      best_cost = c;
      best = q;
    }
  }
  if (!(best_cost >= 0.0) || !is_finite(best_cost))
    return failed(std::move(out), Reason::kNotConverged, "the fit under the code did not converge");
  // Released from the code's priors, does the hypothesis' solution fall into a
  // deeper free minimum? Then the free fit had stopped in a local one.
  {
    Params q = best;
    const double c = levenberg_marquardt(pr, q, 30);
    // (lower by a hundredth of a residual variance: another basin, not the same
    // minimum met again to the LM's tolerance)
    if (c < free_cost - 0.01 * s2 && is_finite(c)) {
      StripeFit f;
      f.reason = Reason::kOk;
      set_model(f, pr, q, first_line);
      f.r2 = std::clamp(1.0 - residual_sse(pr, q) / st.sst, 0.0, 1.0);
      fit_uncertainty(pr, q, f);
      out.free_fit = f;
      free_cost = c;
    }
  }
  out.distance = std::sqrt(std::max(0.0, best_cost - free_cost) / s2);
  if (!is_finite(out.distance)) {
    out.distance = 0.0;
    out.free_fit.reset();
    return failed(std::move(out), Reason::kNotConverged, "the likelihood-ratio distance is not finite");
  }
  out.reason = Reason::kOk;
  out.fit.reason = Reason::kOk;
  set_model(out.fit, ph, best, first_line);
  out.fit.r2 = std::clamp(1.0 - residual_sse(ph, best) / st.sst, 0.0, 1.0);
  return out;
}

double stripe_profile_level(const StripeFit& fit, double line) noexcept {
  if (!fit.ok() || !(fit.period_lines > 0.0)) return 0.0;
  // Same as Problem::evaluate, with the phase referred to line 0.
  const double P = fit.period_lines;
  const LineKernel k(fit.blur_sigma_lines);
  double v = 0.0;
  for (int j = -k.r; j <= k.r; ++j) {
    const double c = (line - j) / P + fit.phase;
    v += k.w[j + k.r] * box_square(c, std::max(0.5, fit.exposure_lines) / P, fit.duty).g;
  }
  return fit.offset + fit.amplitude * v;
}

}  // namespace vlcloc
