// The on-time integral of a lamp's PWM: a unit-period square wave that is on in
// [n, n + duty) has been on for I(x) = floor(x) duty + min(frac(x), duty) up to x
// (cycles). A line's exposure over [c, c + w] cycles sees (I(c + w) - I(c)) / w of
// the light: the simulator's exact exposure integral and the decoder's stripe model
// (stripe_fit.cpp). Internal to src/.
#pragma once

#include <algorithm>
#include <cmath>

namespace vlcloc::detail {

inline double pwm_on_time(double x, double duty) noexcept {
  const double n = std::floor(x);
  return n * duty + std::min(x - n, duty);
}

}  // namespace vlcloc::detail
