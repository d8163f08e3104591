// ID matching (docs/decoding.md, "ID matching"): the nearest lamp of the map in
// (frequency, duty), distances in units of the tolerances.
//
// First from the stripe fit's estimate and standard errors: a Mahalanobis distance
// with covariance diag(tolerance^2) + the fit's covariance. That quadratic picture
// fails where only the fundamental survives the smoothing (small lamps, short
// periods): duty and blur trade off along a curved valley with several basins and
// the fit may stop in the wrong one with a small standard error. So when it does
// not give a clean match, each lamp whose frequency alone is close enough is
// tested on the profile itself (test_stripe_hypothesis: the fit under that lamp's
// code against the free fit, the same distance in the quadratic limit), and those
// exact distances decide.
#include "stages.hpp"

#include <cmath>
#include <limits>
#include <sstream>

namespace vlcloc::decoder_detail {
namespace {

// Distance of the lamp's (frequency, duty) to each map lamp: dist with the
// covariance of both, dist_f by the frequency alone.
void distances(const DetectedLamp& L, const LedMap& map, const DecoderOptions& o, double duty_tol,
               std::vector<double>& dist, std::vector<double>& dist_f) {
  const double sf = is_finite(L.frequency_sigma_hz) ? L.frequency_sigma_hz : 0.0;
  const double sd = is_finite(L.duty_sigma) ? L.duty_sigma : 0.0;
  const double rho =
      is_finite(L.frequency_duty_correlation) ? std::clamp(L.frequency_duty_correlation, -1.0, 1.0) : 0.0;
  dist.assign(map.lamps.size(), 0.0);
  dist_f.assign(map.lamps.size(), 0.0);
  for (std::size_t i = 0; i < map.lamps.size(); ++i) {
    const Lamp& ml = map.lamps[i];
    const double vf = L.frequency_hz - ml.frequency_hz, vd = L.duty_cycle - ml.duty_cycle;
    const double tf = o.frequency_tolerance * ml.frequency_hz;
    const double a = tf * tf + sf * sf, c = duty_tol * duty_tol + sd * sd, b = rho * sf * sd;
    const double det = a * c - b * b;
    dist[i] = std::sqrt(std::max(0.0, (c * vf * vf - 2.0 * b * vf * vd + a * vd * vd) / det));
    dist_f[i] = std::abs(vf) / std::sqrt(a);
  }
}

// The best and second-best distances.
struct TwoBest {
  std::size_t best = 0;
  double d1 = 0.0, d2 = 0.0;
};
TwoBest two_best(const std::vector<double>& dist) {
  TwoBest t;
  t.d1 = t.d2 = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < dist.size(); ++i) {
    if (dist[i] < t.d1) {
      t.d2 = t.d1;
      t.d1 = dist[i];
      t.best = i;
    } else if (dist[i] < t.d2) {
      t.d2 = dist[i];
    }
  }
  return t;
}

// The stripe ID test (DecoderOptions::stripe_id_test): replaces dist[i] by the
// exact distance of each lamp near in frequency; returns how many were tested.
// When a test finds a deeper free minimum, the lamp's features are re-read from
// it and every lamp is tested again from there (once).
std::size_t stripe_id_test(Measured& m, const Camera& cam, const LedMap& map, const DecoderOptions& o, double duty_tol,
                           std::vector<double>& dist, std::vector<double>& dist_f) {
  DetectedLamp& L = m.lamp;
  std::size_t tested = 0;
  for (int pass = 0; pass < 2 && !m.profile.empty() && m.fit.ok() && cam.line_time_s > 0.0; ++pass) {
    std::vector<std::pair<std::size_t, double>> exact;
    bool refit = false;
    for (std::size_t i = 0; i < map.lamps.size() && !refit; ++i) {
      const Lamp& ml = map.lamps[i];
      // A lamp whose frequency alone is too far cannot come within the margin.
      if (!(dist_f[i] <= 1.0 + o.ambiguity_margin) || !(ml.frequency_hz > 0.0)) continue;
      StripeCode code;
      code.period_lines = 1.0 / (ml.frequency_hz * cam.line_time_s);
      // An exposure close to a whole number of the code's periods erases its stripes
      // (fundamental x |sinc(E / P)|): what is left of the profile cannot vouch for
      // that code, its distance stays the standard errors' one.
      if (m.exposure_lines > 0.0) {
        const double x = kPi * m.exposure_lines / code.period_lines;
        if (std::abs(std::sin(x) / x) < kMinStripeSinc) continue;
      }
      code.period_tolerance_lines = o.frequency_tolerance * code.period_lines;
      code.duty = ml.duty_cycle;
      code.duty_tolerance = duty_tol;
      const StripeHypothesis h = test_stripe_hypothesis(m.profile, m.profile_first_line, m.exposure_lines, m.clip,
                                                        m.ambient, m.blur_centre_lines, m.blur_prior_lines, m.fit, code);
      if (!h.ok()) continue;
      if (h.free_fit && pass == 0) {
        // The free fit had stopped in a local minimum: the lamp's features are
        // re-read from the deeper one, and every lamp is tested again from there.
        m.fit = *h.free_fit;
        set_stripe_features(L, m.fit, m.ambient, m.line_first, m.line_last, static_cast<double>(m.profile.size()),
                            cam, o);
        refit = true;
      }
      exact.emplace_back(i, h.distance);
    }
    if (refit) {
      if (L.frequency_hz <= 0.0) break;
      distances(L, map, o, duty_tol, dist, dist_f);
      continue;
    }
    for (const auto& [i, d] : exact) dist[i] = d;
    tested = exact.size();
    break;
  }
  return tested;
}

// The duty tolerance of the match. Under an unknown monotone tone curve T the
// stored profile is T(linear profile): the period and the plateaus stay where they
// are, but the stripe model (linear in the light) reads the duty where the ramps
// between on and off lines cross its mid level, and T moves that crossing anywhere
// within the ramps. A box exposure of E lines and a Gaussian blur of sigma lines
// make ramps ~E + 2 sigma wide, so the duty is off by up to (E + 2 sigma) / P (a
// gamma of 2.2 crosses at ~0.22 of the linear swing: +0.56 E / P); half of that
// width is added to the map's tolerance in quadrature. A linear response adds nothing.
double duty_tolerance_for(const Measured& m, const DecoderOptions& o, bool tone_curve_unknown) {
  if (!tone_curve_unknown || !m.fit.ok() || !(m.fit.period_lines > 0.0)) return o.duty_tolerance;
  const double ramp = std::max(0.0, m.fit.exposure_lines) + 2.0 * std::max(0.0, m.fit.blur_sigma_lines);
  const double allow = std::min(0.5, 0.5 * ramp / m.fit.period_lines);
  return std::hypot(o.duty_tolerance, allow);
}

}  // namespace

bool response_unknown(const DecoderOptions& o, const ImageView& image) {
  return o.tone_curve == ToneCurve::kUnknown || (o.tone_curve == ToneCurve::kAuto && image.channels >= 3);
}

void match(Measured& m, const Camera& cam, const LedMap& map, const DecoderOptions& o, bool tone_curve_unknown) {
  DetectedLamp& L = m.lamp;
  L.map_index.reset();
  L.id.clear();
  L.confidence = 0.0;
  std::ostringstream why;
  why.precision(4);
  if (L.frequency_hz <= 0.0) {
    L.reason = Reason::kUnknownLamp;
    why << "frequency not measured (" << L.periods_in_view << " periods in view)";
    L.why = why.str();
    return;
  }
  const double duty_tol = duty_tolerance_for(m, o, tone_curve_unknown);
  std::vector<double> dist, dist_f;
  distances(L, map, o, duty_tol, dist, dist_f);
  TwoBest t = two_best(dist);
  const bool clean = t.d1 <= 1.0 && !(t.d2 - t.d1 < o.ambiguity_margin);
  const std::size_t tested = o.stripe_id_test && !clean ? stripe_id_test(m, cam, map, o, duty_tol, dist, dist_f) : 0;
  if (tested > 0) t = two_best(dist);
  const std::size_t best = t.best;
  const double d1 = t.d1, d2 = t.d2;
  if (L.frequency_hz <= 0.0) {
    L.reason = Reason::kUnknownLamp;
    why << "frequency not measured (" << L.periods_in_view << " periods in view)";
    L.why = why.str();
    return;
  }
  if (!(d1 <= 1.0)) {
    L.reason = Reason::kUnknownLamp;
    why << "matches no lamp: " << L.frequency_hz << " Hz (+-" << L.frequency_sigma_hz << "), duty "
        << L.duty_cycle << " (+-" << L.duty_sigma << ")";
    if (tested > 0) why << "; nearest by the stripes: " << map.lamps[best].id << " at " << d1;
    L.why = why.str();
    return;
  }
  // Confidence: closeness to the best lamp times separation from the second.
  const double sep = std::isfinite(d2) ? d2 - d1 : std::numeric_limits<double>::infinity();
  const double conf = std::exp(-0.5 * d1 * d1) *
                      (std::isfinite(sep) ? 1.0 - std::exp(-0.5 * sep * sep / (o.ambiguity_margin * o.ambiguity_margin + 1e-12)) : 1.0);
  if (sep < o.ambiguity_margin) {
    L.reason = Reason::kAmbiguous;
    why << "ambiguous: " << L.frequency_hz << " Hz, duty " << L.duty_cycle << " fits "
        << map.lamps[best].id << " and another lamp";
    L.why = why.str();
    return;
  }
  if (conf < o.min_confidence) {
    L.reason = Reason::kUnknownLamp;
    why << "low confidence " << conf << " for " << map.lamps[best].id;
    L.why = why.str();
    return;
  }
  L.map_index = best;
  L.id = map.lamps[best].id;
  L.confidence = conf;
  L.reason = Reason::kOk;
  L.why.clear();
}

}  // namespace vlcloc::decoder_detail
