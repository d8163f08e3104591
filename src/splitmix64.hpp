// SplitMix64 (Steele, Lea, Flood 2014, the seeding generator of xoshiro): one 64-bit
// input to a well-mixed 64-bit output, for deriving independent seeds (per lamp,
// per frame) from one user seed. Internal to src/.
#pragma once

#include <cstdint>

namespace vlcloc::detail {

inline std::uint64_t splitmix64(std::uint64_t x) noexcept {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

}  // namespace vlcloc::detail
