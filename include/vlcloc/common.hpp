// Shared vocabulary: the reasons a per-frame computation can fail, and the
// finite-number checks every public function runs on its inputs.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <cstddef>
#include <initializer_list>
#include <string_view>
#include <type_traits>
#include <vector>

namespace vlcloc {

// Why a per-frame result carries no value. Per-frame outcomes are values, not
// exceptions: a robot's loop should never need a try/catch to survive a frame.
enum class Reason {
  kOk = 0,
  kInvalidInput,        // NaN/Inf, non-positive radius or focal length, ...
  kDegenerateGeometry,  // lamps coincide, conic is not an ellipse, camera in the lamp plane
  kNoIntersection,      // the patent's two circles do not meet
  kAmbiguous,           // a decision the method cannot make (e.g. the patent with ROLL = 0)
  kNotEnoughLamps,      // fewer lamps in view than the method needs
  kNoAttitude,          // the method needs gravity/compass and none was given
  kNoLamp,              // no lamp found in the frame
  kUnknownLamp,         // lamps found but none matched the map
  kOutlier,             // the solution failed a consistency check
  kNotConverged,        // an iterative method did not converge
  kUnavailable,         // the component was not built (e.g. no Ceres)
  kRejected,            // a refinement that did not improve the start was rejected
};

constexpr std::string_view to_string(Reason r) noexcept {
  switch (r) {
    case Reason::kOk: return "ok";
    case Reason::kInvalidInput: return "invalid input";
    case Reason::kDegenerateGeometry: return "degenerate geometry";
    case Reason::kNoIntersection: return "no intersection";
    case Reason::kAmbiguous: return "ambiguous";
    case Reason::kNotEnoughLamps: return "not enough lamps";
    case Reason::kNoAttitude: return "no attitude";
    case Reason::kNoLamp: return "no lamp in view";
    case Reason::kUnknownLamp: return "unknown lamp";
    case Reason::kOutlier: return "outlier";
    case Reason::kNotConverged: return "not converged";
    case Reason::kUnavailable: return "unavailable";
    case Reason::kRejected: return "rejected";
  }
  return "unknown reason";
}

inline bool is_finite(double v) noexcept { return std::isfinite(v); }

template <typename Derived>
bool is_finite(const Eigen::MatrixBase<Derived>& m) noexcept {
  // allFinite() is false for any NaN or Inf entry.
  return m.allFinite();
}

// A read-only view of contiguous values: the subset of C++20's std::span<const T> that
// the solvers need, so that a vector, an array, a pointer and a count or a braced list
// all pass without a copy of the container. Span<const T> only (the solvers read).
template <typename T>
class Span {
  static_assert(std::is_const_v<T>, "vlcloc::Span is read-only: write Span<const T>");
  using value_type = std::remove_const_t<T>;

 public:
  constexpr Span() noexcept = default;
  constexpr Span(T* data, std::size_t size) noexcept : data_(data), size_(data == nullptr ? 0 : size) {}
  Span(const std::vector<value_type>& v) noexcept
      : data_(v.data()), size_(v.size()) {}  // NOLINT: implicit, as std::span
  template <std::size_t N>
  constexpr Span(const std::array<value_type, N>& a) noexcept : data_(a.data()), size_(N) {}  // NOLINT
  template <std::size_t N>
  constexpr Span(T (&a)[N]) noexcept : data_(a), size_(N) {}  // NOLINT
  // The list's values live until the end of the full expression: enough for a call
  // (GCC warns that the Span does not extend their life, which is meant).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Winit-list-lifetime"
#endif
  constexpr Span(std::initializer_list<value_type> l) noexcept : data_(l.begin()), size_(l.size()) {}  // NOLINT
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

  constexpr T* data() const noexcept { return data_; }
  constexpr std::size_t size() const noexcept { return size_; }
  constexpr bool empty() const noexcept { return size_ == 0; }
  constexpr T& operator[](std::size_t i) const noexcept { return data_[i]; }
  constexpr T* begin() const noexcept { return data_; }
  constexpr T* end() const noexcept { return data_ + size_; }

 private:
  T* data_ = nullptr;
  std::size_t size_ = 0;
};

constexpr double kPi = 3.14159265358979323846;
constexpr double deg_to_rad(double deg) noexcept { return deg * kPi / 180.0; }
constexpr double rad_to_deg(double rad) noexcept { return rad * 180.0 / kPi; }

}  // namespace vlcloc
