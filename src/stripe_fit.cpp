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

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <vector>

namespace vlcloc {
namespace {

// On-time integral I(c) = int_0^c on(u) du = floor(c) duty + min(frac(c), duty), and
// its integral J(c) = int_0^c I(u) du.
inline double on_integral(double c, double duty) noexcept {
  const double fl = std::floor(c);
  return fl * duty + std::min(c - fl, duty);
}

// J(c) and dJ/dduty for any c, whole cycles taken out in closed form.
inline void on_integral2_d(double c, double duty, double& J, double& dJ) noexcept {
  const double n = std::floor(c), f = c - n;
  J = duty * n * (n - 1.0) * 0.5 + n * (duty - 0.5 * duty * duty) + n * duty * f;
  dJ = n * (n - 1.0) * 0.5 + n * (1.0 - duty) + n * f;
  if (f <= duty) {
    J += 0.5 * f * f;
  } else {
    J += 0.5 * duty * duty + duty * (f - duty);
    dJ += f - duty;
  }
}

// K(c) = int_0^c J(u) du and dK/dduty, closed form (c = n + f):
//   K(n) = duty n(n-1)(n-2)/6 + (3 duty/2 - duty^2/2) n(n-1)/2 + n (duty/2 - duty^2/2 + duty^3/6)
//   K(n + f) = K(n) + J(n) f + n duty f^2/2 + h3(f),
//   h3(f) = f^3/6 (f <= duty), duty^3/6 + duty f^2/2 - duty^2 f/2 (f > duty).
inline void on_integral3_d(double c, double duty, double& K, double& dK) noexcept {
  const double n = std::floor(c), f = c - n, d = duty;
  const double n1 = n * (n - 1.0) * 0.5, n2 = n * (n - 1.0) * (n - 2.0) / 6.0;
  const double an = d * n1 + n * (d - 0.5 * d * d), dan = n1 + n * (1.0 - d);
  K = d * n2 + (1.5 * d - 0.5 * d * d) * n1 + n * (0.5 * d - 0.5 * d * d + d * d * d / 6.0) + an * f +
      0.5 * n * d * f * f;
  dK = n2 + (1.5 - d) * n1 + n * (0.5 - d + 0.5 * d * d) + dan * f + 0.5 * n * f * f;
  if (f <= d) {
    K += f * f * f / 6.0;
  } else {
    K += d * d * d / 6.0 + 0.5 * d * f * f - 0.5 * d * d * f;
    dK += 0.5 * (f - d) * (f - d);
  }
}

// The square wave averaged over the exposure window [c0, c0 + w1] and then over
// a triangle of two boxes of width wb (the Gaussian blur sigma, wb = sigma sqrt(6):
// same variance, nearly the same shape): g = third difference of K over
// (w1, wb, wb) / (w1 wb^2), with its derivatives. The third difference does not
// change when c0 moves by whole cycles, so c0 is reduced to [0, 1) for precision.
struct Smoothed {
  double g, dc, dw1, dwb, dduty;
};
inline Smoothed smoothed_square(double c0, double w1, double wb, double duty) noexcept {
  c0 -= std::floor(c0);
  // Corners c0 + e1 w1 + m wb, m = 0, 1 (twice), 2; sign (-1)^(3 - e1 - m).
  double K[2][3], dK[2][3], J[2][3], dJ[2][3];
  for (int e1 = 0; e1 < 2; ++e1)
    for (int m = 0; m < 3; ++m) {
      const double c = c0 + e1 * w1 + m * wb;
      on_integral3_d(c, duty, K[e1][m], dK[e1][m]);
      on_integral2_d(c, duty, J[e1][m], dJ[e1][m]);
    }
  const auto third = [](const double (&v)[2][3]) {
    return (v[1][2] - 2.0 * v[1][1] + v[1][0]) - (v[0][2] - 2.0 * v[0][1] + v[0][0]);
  };
  const double inv = 1.0 / (w1 * wb * wb);
  Smoothed s;
  s.g = third(K) * inv;
  s.dc = third(J) * inv;
  s.dduty = third(dK) * inv;
  // d/dw1: second difference over (wb, wb) of J at c0 + w1.
  s.dw1 = (J[1][2] - 2.0 * J[1][1] + J[1][0]) * inv - s.g / w1;
  // d/dwb, both blur boxes together: d/dwb [K(x + 2wb) - 2K(x + wb) + K(x)] = 2J(x + 2wb) - 2J(x + wb).
  const double num = (2.0 * J[1][2] - 2.0 * J[1][1]) - (2.0 * J[0][2] - 2.0 * J[0][1]);
  s.dwb = num * inv - 2.0 * s.g / wb;
  return s;
}

// Parameters: P (period, lines), phi (cycles at local line 0), duty, amplitude,
// offset, smoothing (lines: the exposure, or the extra blur on top of a known one).
using Params = std::array<double, 6>;

struct Problem {
  const std::vector<double>& y;
  double known_exposure = 0.0;  // lines; < 0: the exposure is fitted (p[5])
  double clip = 0.0;            // > 0: model clipped at this level
  double blur_box = 0.0;        // lines; width of each of the two blur boxes, fixed
  double off_level = -1.0;      // >= 0: prior on the offset (the lamp's off level = ambient)
  double off_weight = 0.0;      // weight of that prior, in samples

  // Windows never shrink to zero so that the model stays continuous in the phase.
  double smoothing(const Params& p) const noexcept {
    return std::max(0.1, known_exposure >= 0.0 ? known_exposure : p[5]);
  }
  double blur(const Params&) const noexcept { return std::max(0.3, blur_box); }
  // Model value and (when J != nullptr) its gradient in the 6 parameters.
  double model(const Params& p, int i, double* J = nullptr) const noexcept {
    const double P = p[0], E = smoothing(p), b = blur(p);
    // The blur triangle (width 2 wb) is centred on the line: it starts wb earlier.
    const double c = i / P + p[1] - b / P;
    const Smoothed t = smoothed_square(c, E / P, b / P, p[2]);
    const double v = p[4] + p[3] * t.g;
    const bool clipped = clip > 0.0 && v > clip;
    if (J) {
      if (clipped) {
        for (int k = 0; k < 6; ++k) J[k] = 0.0;
      } else {
        const double dcdP = (-i + b) / (P * P);
        J[0] = p[3] * (t.dc * dcdP - t.dw1 * E / (P * P) - t.dwb * b / (P * P));
        J[1] = p[3] * t.dc;
        J[2] = p[3] * t.dduty;
        J[3] = t.g;
        J[4] = 1.0;
        J[5] = known_exposure >= 0.0 || p[5] < 0.1 ? 0.0 : p[3] * t.dw1 / P;
      }
    }
    return clipped ? clip : v;
  }
  double sse(const Params& p) const noexcept {
    double s = 0.0;
    for (int i = 0; i < static_cast<int>(y.size()); ++i) {
      const double r = y[i] - model(p, i);
      s += r * r;
    }
    if (off_level >= 0.0) s += off_weight * (p[4] - off_level) * (p[4] - off_level);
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
  }
};

// Levenberg-Marquardt with the analytic Jacobian (the model is piecewise smooth in
// the parameters as long as both windows are non-zero).
double levenberg_marquardt(const Problem& pr, Params& p, int max_iter) {
  const int n = static_cast<int>(pr.y.size());
  pr.clamp(p);
  double cost = pr.sse(p);
  double lambda = 1e-3;
  std::vector<double> m0(n);
  Eigen::Matrix<double, Eigen::Dynamic, 6> J(n, 6);
  Eigen::VectorXd r(n);
  for (int it = 0; it < max_iter; ++it) {
    for (int i = 0; i < n; ++i) {
      double g[6];
      m0[i] = pr.model(p, i, g);
      r(i) = pr.y[i] - m0[i];
      for (int j = 0; j < 6; ++j) J(i, j) = g[j];
    }
    Eigen::Matrix<double, 6, 6> JtJ = J.transpose() * J;
    Eigen::Matrix<double, 6, 1> g = J.transpose() * r;
    if (pr.off_level >= 0.0) {
      JtJ(4, 4) += pr.off_weight;
      g(4) += pr.off_weight * (pr.off_level - p[4]);
    }
    bool improved = false;
    for (int tries = 0; tries < 8; ++tries) {
      Eigen::Matrix<double, 6, 6> A = JtJ;
      for (int j = 0; j < 6; ++j) A(j, j) += lambda * JtJ(j, j) + 1e-12;
      const Eigen::Matrix<double, 6, 1> dx = A.ldlt().solve(g);
      if (!dx.allFinite()) break;
      Params q = p;
      for (int j = 0; j < 6; ++j) q[j] += dx(j);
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

}  // namespace

StripeFit fit_stripe_profile(const std::vector<double>& y, double first_line, double exposure_lines,
                             double clip_level, double blur_sigma_lines, double off_level) {
  StripeFit out;
  const int n = static_cast<int>(y.size());
  if (n < 6 || !is_finite(first_line)) return out;
  for (double v : y)
    if (!is_finite(v)) return out;
  double mean = 0.0, lo = y[0], hi = y[0];
  for (double v : y) {
    mean += v;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  mean /= n;
  double sst = 0.0;
  for (double v : y) sst += (v - mean) * (v - mean);
  if (!(hi > lo) || !(sst > 0.0)) return out;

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
  struct Peak {
    double P, power;
    std::complex<double> z;
  };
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
  // Local maxima, strongest first; at most three starts.
  std::vector<Peak> peaks;
  for (std::size_t k = 0; k < grid.size(); ++k) {
    const bool left = k == 0 || grid[k].power >= grid[k - 1].power;
    const bool right = k + 1 == grid.size() || grid[k].power >= grid[k + 1].power;
    if (left && right) peaks.push_back(grid[k]);
  }
  std::sort(peaks.begin(), peaks.end(), [](const Peak& a, const Peak& b) { return a.power > b.power; });
  if (peaks.empty()) return out;
  if (peaks.size() > 2) peaks.resize(2);

  // A triangle of two boxes of width sigma sqrt(6) stands for the Gaussian blur.
  Problem pr{y, exposure_lines > 0.0 ? exposure_lines : -1.0, clip_level,
             blur_sigma_lines > 0.0 ? blur_sigma_lines * std::sqrt(6.0) : 0.0,
             // When the stripes are smoothed into a near-sinusoid, (duty, offset) and
             // (1 - duty, lower offset) fit alike; the off level (ambient) decides.
             off_level >= 0.0 && is_finite(off_level) ? off_level : -1.0, 0.25 * n};
  const double duty0 = std::clamp((mean - lo) / (hi - lo), 0.1, 0.9);
  double best_cost = -1.0;
  Params best{};
  for (const Peak& pk : peaks) {
    if (pk.power < 0.5 * peaks.front().power) break;
    for (const double duty_start : {duty0}) {
      Params p;
      p[0] = pk.P;
      p[2] = duty_start;
      p[3] = hi - lo;
      p[4] = pr.off_level >= 0.0 ? pr.off_level : lo;
      p[3] = hi - p[4] > 0.0 ? hi - p[4] : hi - lo;
      p[5] = pr.known_exposure >= 0.0 ? 0.0 : std::min(1.0, 0.5 * pk.P);
      const double w = pr.smoothing(p) / pk.P;
      // Fundamental of the on-for-duty square wave at c = i/P + phi + w/2:
      // arg Z = 2 pi (phi + w/2) - pi duty.
      p[1] = (std::arg(pk.z) + kPi * duty_start) / (2.0 * kPi) - 0.5 * w;
      const double c = levenberg_marquardt(pr, p, 30);
      if (best_cost < 0.0 || c < best_cost) {
        best_cost = c;
        best = p;
      }
    }
  }
  if (best_cost < 0.0) return out;
  out.ok = true;
  out.period_lines = best[0];
  double phase = best[1] - first_line / best[0];
  phase -= std::floor(phase);
  out.phase = phase;
  out.duty = best[2];
  out.amplitude = best[3];
  out.offset = best[4];
  out.exposure_lines = pr.smoothing(best);
  out.blur_box_lines = pr.blur(best);
  out.r2 = std::clamp(1.0 - best_cost / sst, 0.0, 1.0);
  return out;
}

double stripe_profile_level(const StripeFit& fit, double line) noexcept {
  if (!fit.ok || !(fit.period_lines > 0.0)) return 0.0;
  // Same argument as Problem::model, with the phase referred to line 0.
  const double P = fit.period_lines, b = fit.blur_box_lines;
  const double c = line / P + fit.phase - b / P;
  return fit.offset + fit.amplitude * smoothed_square(c, fit.exposure_lines / P, b / P, fit.duty).g;
}

}  // namespace vlcloc
