// The moving refinement's column dot products (src/column_dots.hpp) against Eigen's own
// dot products of the same columns: the same values to the last bit, for every length
// from 0 to 41 (each tail of the four-wide blocks) and every count of columns at once.
#include "column_dots.hpp"

#include <catch2/catch.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

namespace {

// Bit equality (0.0 and -0.0 apart, as a NaN would be).
bool column_dots_same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

template <int K>
void check_column_dots(const Eigen::MatrixXd& M, std::ptrdiff_t begin, std::ptrdiff_t n) {
  const double* x[K];
  for (int k = 0; k < K; ++k) x[k] = M.data() + (k + 1) * M.outerStride() + begin;
  double out[K];
  vlcloc::detail::column_dots<K>(x, M.data() + begin, n, out);
  for (int k = 0; k < K; ++k) {
    const double eigen = M.col(k + 1).segment(begin, n).dot(M.col(0).segment(begin, n));
    INFO("K " << K << " k " << k << " begin " << begin << " n " << n);
    CHECK(column_dots_same_bits(out[k], eigen));
  }
}

}  // namespace

TEST_CASE("column_dots: Eigen's dot products bit for bit", "[refinement]") {
  std::mt19937 rng(7);
  std::normal_distribution<double> N(0.0, 1.0);
  Eigen::MatrixXd M(47, 9);
  for (Eigen::Index i = 0; i < M.size(); ++i) M.data()[i] = N(rng) * std::exp(3.0 * N(rng));
  for (std::ptrdiff_t begin : {0, 1, 3}) {
    for (std::ptrdiff_t n = 0; n <= 41; ++n) {
      check_column_dots<1>(M, begin, n);
      check_column_dots<3>(M, begin, n);
      check_column_dots<6>(M, begin, n);
    }
  }
  // gram6 and cross_dots6x3 as the refinement calls them: Hq of a group of rows, the
  // gradient moments of all.
  const double* col[9];
  for (int j = 0; j < 9; ++j) col[j] = M.data() + j * M.outerStride();
  Eigen::Matrix<double, 6, 6> H;
  vlcloc::detail::gram6(col, 5, 37, &H);
  Eigen::Matrix<double, 6, 3> G;
  vlcloc::detail::cross_dots6x3(col, col + 6, 47, &G);
  Eigen::Matrix<double, 6, 3> G_eigen;  // as add_moving_lamp formed it before: column by column
  for (int j = 0; j < 3; ++j) G_eigen.col(j).noalias() = M.leftCols<6>().transpose() * M.col(6 + j);
  for (int j = 0; j < 6; ++j) {
    for (int k = 0; k < 6; ++k) {
      CHECK(column_dots_same_bits(H(k, j),
                                  M.col(std::min(j, k)).segment(5, 37).dot(M.col(std::max(j, k)).segment(5, 37))));
    }
    for (int k = 0; k < 3; ++k) CHECK(column_dots_same_bits(G(j, k), G_eigen(j, k)));
  }
}
