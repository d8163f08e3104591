// Forward-mode automatic differentiation without Ceres: Dual<N> is a value a and its
// gradient v with respect to N parameters (a dual number with N infinitesimal parts,
// f(a + v e) = f(a) + f'(a) v e with e^2 = 0). It carries the templated model code of
// the dense refinement (the centre-only lamp's pixel, Exp of the rotation vector) so
// that the dense backend needs no Ceres; the Ceres backend instantiates the same code
// with ceres::Jet. Every operation uses the formula ceres::Jet uses (e.g. the quotient's
// value is f.a * (1 / g.a)), so the two types give the same bits on the same code
// (tests/test_dual.cpp). Internal: not installed.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <limits>

namespace vlcloc::detail {

template <int N>
struct Dual {
  using Gradient = Eigen::Matrix<double, N, 1>;
  double a = 0.0;                 // the value
  Gradient v = Gradient::Zero();  // d value / d parameter k, k < N

  Dual() = default;
  explicit Dual(double value) : a(value) {}
  // The parameter k itself: gradient e_k.
  Dual(double value, int k) : a(value) { v[k] = 1.0; }
  Dual(double value, const Gradient& gradient) : a(value), v(gradient) {}

  Dual& operator+=(const Dual& y) { return *this = *this + y; }
  Dual& operator-=(const Dual& y) { return *this = *this - y; }
  Dual& operator*=(const Dual& y) { return *this = *this * y; }
  Dual& operator/=(const Dual& y) { return *this = *this / y; }
  Dual& operator+=(double s) { return *this = *this + s; }
  Dual& operator-=(double s) { return *this = *this - s; }
  Dual& operator*=(double s) { return *this = *this * s; }
  Dual& operator/=(double s) { return *this = *this / s; }
};

template <int N>
Dual<N> operator+(const Dual<N>& f) {
  return f;
}
template <int N>
Dual<N> operator-(const Dual<N>& f) {
  return Dual<N>(-f.a, -f.v);
}
template <int N>
Dual<N> operator+(const Dual<N>& f, const Dual<N>& g) {
  return Dual<N>(f.a + g.a, f.v + g.v);
}
template <int N>
Dual<N> operator+(const Dual<N>& f, double s) {
  return Dual<N>(f.a + s, f.v);
}
template <int N>
Dual<N> operator+(double s, const Dual<N>& f) {
  return Dual<N>(f.a + s, f.v);
}
template <int N>
Dual<N> operator-(const Dual<N>& f, const Dual<N>& g) {
  return Dual<N>(f.a - g.a, f.v - g.v);
}
template <int N>
Dual<N> operator-(const Dual<N>& f, double s) {
  return Dual<N>(f.a - s, f.v);
}
template <int N>
Dual<N> operator-(double s, const Dual<N>& f) {
  return Dual<N>(s - f.a, -f.v);
}
// (f g)' = f g' + f' g
template <int N>
Dual<N> operator*(const Dual<N>& f, const Dual<N>& g) {
  return Dual<N>(f.a * g.a, f.a * g.v + f.v * g.a);
}
template <int N>
Dual<N> operator*(const Dual<N>& f, double s) {
  return Dual<N>(f.a * s, f.v * s);
}
template <int N>
Dual<N> operator*(double s, const Dual<N>& f) {
  return Dual<N>(f.a * s, f.v * s);
}
// (f / g)' = (f' - (f / g) g') / g
template <int N>
Dual<N> operator/(const Dual<N>& f, const Dual<N>& g) {
  const double g_inv = 1.0 / g.a;
  const double f_by_g = f.a * g_inv;
  return Dual<N>(f_by_g, (f.v - f_by_g * g.v) * g_inv);
}
// (s / g)' = -s g' / g^2
template <int N>
Dual<N> operator/(double s, const Dual<N>& g) {
  const double minus_s_by_g2 = -s / (g.a * g.a);
  return Dual<N>(s / g.a, g.v * minus_s_by_g2);
}
template <int N>
Dual<N> operator/(const Dual<N>& f, double s) {
  const double s_inv = 1.0 / s;
  return Dual<N>(f.a * s_inv, f.v * s_inv);
}

// Comparisons see the values only (a branch is taken at the point, as in ceres::Jet).
#define VLCLOC_DUAL_COMPARISON(op)                                \
  template <int N>                                                \
  bool operator op(const Dual<N>& f, const Dual<N>& g) noexcept { \
    return f.a op g.a;                                            \
  }                                                               \
  template <int N>                                                \
  bool operator op(const Dual<N>& f, double s) noexcept {         \
    return f.a op s;                                              \
  }                                                               \
  template <int N>                                                \
  bool operator op(double s, const Dual<N>& g) noexcept {         \
    return s op g.a;                                              \
  }
VLCLOC_DUAL_COMPARISON(<)
VLCLOC_DUAL_COMPARISON(<=)
VLCLOC_DUAL_COMPARISON(>)
VLCLOC_DUAL_COMPARISON(>=)
VLCLOC_DUAL_COMPARISON(==)
VLCLOC_DUAL_COMPARISON(!=)
#undef VLCLOC_DUAL_COMPARISON

// sqrt' = 1 / (2 sqrt)
template <int N>
Dual<N> sqrt(const Dual<N>& f) {
  const double s = std::sqrt(f.a);
  const double two_s_inv = 1.0 / (2.0 * s);
  return Dual<N>(s, f.v * two_s_inv);
}
template <int N>
Dual<N> sin(const Dual<N>& f) {
  return Dual<N>(std::sin(f.a), std::cos(f.a) * f.v);
}
template <int N>
Dual<N> cos(const Dual<N>& f) {
  return Dual<N>(std::cos(f.a), -std::sin(f.a) * f.v);
}
// atan2(y, x)' = (x y' - y x') / (x^2 + y^2)
template <int N>
Dual<N> atan2(const Dual<N>& y, const Dual<N>& x) {
  const double r2_inv = 1.0 / (x.a * x.a + y.a * y.a);
  return Dual<N>(std::atan2(y.a, x.a), r2_inv * (-y.a * x.v + x.a * y.v));
}
// |f|' = sign(f) f' (the one-sided derivative at 0 by the sign bit, as ceres::Jet)
template <int N>
Dual<N> abs(const Dual<N>& f) {
  return Dual<N>(std::abs(f.a), std::copysign(1.0, f.a) * f.v);
}
template <int N>
Dual<N> fabs(const Dual<N>& f) {
  return abs(f);
}
template <int N>
bool isfinite(const Dual<N>& f) {
  return std::isfinite(f.a) && f.v.allFinite();
}

}  // namespace vlcloc::detail

namespace Eigen {

// Dual as an Eigen scalar (matrices of Duals: R^T X, ...), as Ceres declares ceres::Jet.
template <int N>
struct NumTraits<vlcloc::detail::Dual<N>> {
  using Real = vlcloc::detail::Dual<N>;
  using NonInteger = vlcloc::detail::Dual<N>;
  using Nested = vlcloc::detail::Dual<N>;
  using Literal = vlcloc::detail::Dual<N>;
  static Real dummy_precision() { return Real(1e-12); }
  static Real epsilon() { return Real(std::numeric_limits<double>::epsilon()); }
  static Real highest() { return Real(std::numeric_limits<double>::max()); }
  static Real lowest() { return Real(-std::numeric_limits<double>::max()); }
  static int digits10() { return NumTraits<double>::digits10(); }
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    ReadCost = 1,
    AddCost = 1,
    MulCost = 3,
    HasFloatingPoint = 1,
    RequireInitialization = 1
  };
};

template <typename BinaryOp, int N>
struct ScalarBinaryOpTraits<vlcloc::detail::Dual<N>, double, BinaryOp> {
  using ReturnType = vlcloc::detail::Dual<N>;
};
template <typename BinaryOp, int N>
struct ScalarBinaryOpTraits<double, vlcloc::detail::Dual<N>, BinaryOp> {
  using ReturnType = vlcloc::detail::Dual<N>;
};

}  // namespace Eigen
