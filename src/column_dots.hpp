// Several dot products of columns at once (internal, not installed): the dense
// refinement's moving lamps (src/refinement.cpp, add_moving_lamp) take each time group's
// Hq and the gradient moments as dot products of the columns of their rows.
#pragma once

#include <Eigen/Core>

#include <cstddef>

#if defined(EIGEN_VECTORIZE_SSE2) && !defined(EIGEN_VECTORIZE_AVX)
#include <emmintrin.h>
#endif

namespace vlcloc::detail {

// out[k] = x[k] . y over n doubles, k < K: the same sums in the same order as Eigen's dot
// product of two dynamic vectors with SSE2 packets (Redux.h: two accumulators of two lanes
// over blocks of four, their sum, the pair left over, the two lanes, the scalar tail), so
// the same values to the last bit; K at once. One dot's chain waits on each of its
// additions; K independent chains keep the adders busy and load y once for all K.
// Other packet sizes (AVX): Eigen's own dot products.
template <int K>
inline void column_dots(const double* const* x, const double* y, std::ptrdiff_t n, double* out) {
#if defined(EIGEN_VECTORIZE_SSE2) && !defined(EIGEN_VECTORIZE_AVX)
  if (n < 2) {
    for (int k = 0; k < K; ++k) out[k] = n == 1 ? x[k][0] * y[0] : 0.0;
    return;
  }
  __m128d p0[K], p1[K];
  const __m128d y0 = _mm_loadu_pd(y);
  for (int k = 0; k < K; ++k) p0[k] = _mm_mul_pd(_mm_loadu_pd(x[k]), y0);
  const std::ptrdiff_t end4 = n / 4 * 4, end2 = n / 2 * 2;
  if (n >= 4) {
    const __m128d y1 = _mm_loadu_pd(y + 2);
    for (int k = 0; k < K; ++k) p1[k] = _mm_mul_pd(_mm_loadu_pd(x[k] + 2), y1);
    for (std::ptrdiff_t i = 4; i < end4; i += 4) {
      const __m128d ya = _mm_loadu_pd(y + i), yb = _mm_loadu_pd(y + i + 2);
      for (int k = 0; k < K; ++k) {
        p0[k] = _mm_add_pd(p0[k], _mm_mul_pd(_mm_loadu_pd(x[k] + i), ya));
        p1[k] = _mm_add_pd(p1[k], _mm_mul_pd(_mm_loadu_pd(x[k] + i + 2), yb));
      }
    }
    for (int k = 0; k < K; ++k) p0[k] = _mm_add_pd(p0[k], p1[k]);
    if (end2 > end4) {
      const __m128d yc = _mm_loadu_pd(y + end4);
      for (int k = 0; k < K; ++k) p0[k] = _mm_add_pd(p0[k], _mm_mul_pd(_mm_loadu_pd(x[k] + end4), yc));
    }
  }
  for (int k = 0; k < K; ++k) {
    double r = _mm_cvtsd_f64(_mm_add_sd(p0[k], _mm_unpackhi_pd(p0[k], p0[k])));
    for (std::ptrdiff_t i = end2; i < n; ++i) r += x[k][i] * y[i];
    out[k] = r;
  }
#else
  const Eigen::Map<const Eigen::VectorXd> yv(y, n);
  for (int k = 0; k < K; ++k) out[k] = Eigen::Map<const Eigen::VectorXd>(x[k], n).dot(yv);
#endif
}

// H (symmetric) = C^T C of rows [begin, begin + n) of six columns col[0..5], as Eigen's
// dot products of the columns' segments (H(k, j) = c[k] . c[j]).
inline void gram6(const double* const* col, std::ptrdiff_t begin, std::ptrdiff_t n, Eigen::Matrix<double, 6, 6>* H) {
  const double* c[6];
  for (int j = 0; j < 6; ++j) c[j] = col[j] + begin;
  double d[6];
  const auto column = [&](int j) {
    for (int k = 0; k <= j; ++k) (*H)(k, j) = (*H)(j, k) = d[k];
  };
  column_dots<1>(c, c[0], n, d), column(0);
  column_dots<2>(c, c[1], n, d), column(1);
  column_dots<3>(c, c[2], n, d), column(2);
  column_dots<4>(c, c[3], n, d), column(3);
  column_dots<5>(c, c[4], n, d), column(4);
  column_dots<6>(c, c[5], n, d), column(5);
}

// G(i, j) = c[i] . m[j] over n rows, i < 6, j < 3 (Eigen's C^T M, coefficient by coefficient:
// its dot products).
inline void cross_dots6x3(const double* const* c, const double* const* m, std::ptrdiff_t n,
                          Eigen::Matrix<double, 6, 3>* G) {
  for (int i = 0; i < 6; ++i) {
    double d[3];
    column_dots<3>(m, c[i], n, d);
    G->row(i) << d[0], d[1], d[2];
  }
}

}  // namespace vlcloc::detail
