// Internal timing helper of the compiled parts (not installed): the decoder's,
// the localizer's and the replay's per-frame milliseconds.
#pragma once

#include <chrono>

namespace vlcloc::detail {

using Clock = std::chrono::steady_clock;

// Milliseconds elapsed since t0 (steady clock).
inline double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

}  // namespace vlcloc::detail
