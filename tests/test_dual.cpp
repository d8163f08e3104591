// Tests of the forward-mode dual number (src/dual.hpp) that differentiates the dense
// refinement's templated model without Ceres: each operation and the model's actual
// functions (the centre-only lamp's pixel, the rim conic, Exp of the rotation vector,
// the angle sensor's priors) against central differences of the same functions in
// double, over random inputs; with Ceres, against ceres::Jet on the same functions.
// And the dense backend's sources, include by include, reach no Ceres header.
#include "dual.hpp"
#include "pose_priors_ceres.hpp"
#include "refinement_model.hpp"
#include "rotation_vector.hpp"

#include <support/scenes.hpp>

#include <catch2/catch.hpp>

#ifdef VLCLOC_HAVE_CERES
#include <ceres/jet.h>
#include <ceres/rotation.h>
// ceres/rotation.h brings glog, whose CHECK (abort on failure, not counted) replaces
// Catch's: Catch's definition restored (this file shares a unity build with others).
#undef CHECK
#define CHECK(...) INTERNAL_CATCH_TEST("CHECK", Catch::ResultDisposition::ContinueOnFailure, __VA_ARGS__)
#endif

#include <array>
#include <cmath>
#include <fstream>
#include <random>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

using namespace vlcloc;
using vlcloc::detail::Dual;

namespace {

// f: R^3 -> R built from every operation the model code uses (+ - * / in all operand
// orders, unary -, compound assignment, sqrt, sin, cos, atan2, abs, fabs, comparisons).
template <typename T>
T dual_test_function(const T* x) {
  using std::abs;
  using std::atan2;
  using std::cos;
  using std::fabs;
  using std::sin;
  using std::sqrt;
  T y = x[0] * x[1] - x[2] / x[1] + 3.0 - x[0] + 2.0 * x[2] - x[1] / 2.0 + 1.5 / x[0] - (-x[2]) + (+x[1]);
  y += sqrt(x[0] * x[0] + x[1] * x[1] + T(1.0)) * sin(x[2]) + cos(x[0] * x[1]);
  y -= atan2(x[1], x[0] - T(1.0)) * abs(x[2] - T(0.3)) + fabs(x[0] - 1.0);
  T z = x[2];
  z *= x[0];
  z /= x[1];
  z += 0.5;
  z -= 2.0;
  z *= 3.0;
  z /= 4.0;
  z -= x[1];
  y += (x[0] > x[1] ? z : -z) + (x[2] <= 0.5 ? x[0] : x[1]) + (1.0 < x[2] ? x[2] : 2.0 * x[2]);
  return y;
}

// The centre-only lamp's raw pixel (refinement_model.hpp) of a random scene: camera,
// lamp and the parameter point x = (t, dtheta), dtheta away from 0 (Rodrigues' branch)
// or at 0 (the dense backend's point: the first-order branch).
struct CentreCase {
  Eigen::Matrix3d R_ref;
  refinement_detail::LampData lamp;
  Eigen::Vector3d velocity;
  std::array<double, 6> x;
};

CentreCase dual_centre_case(std::mt19937& rng, bool at_zero) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const auto s = testing::random_scene(rng);
  CentreCase c;
  c.R_ref = s.map_from_cam.R;
  c.lamp.center = s.lamp_positions[0];
  c.lamp.radius = s.lamp_radius;
  refinement_detail::CentrePoint p;
  p.K = s.camera.K;
  p.distortion << -0.12, 0.05, 0.0008, -0.0005, 0.01, 0.002, 0.001, 0.0005;
  p.R_rel = testing::small_rotation(0.01 * Eigen::Vector3d(U(rng), U(rng), U(rng)));
  p.tau_s = 0.01 * (1.0 + U(rng));
  c.lamp.centre = p;
  c.velocity = Eigen::Vector3d(U(rng), U(rng), 0.2 * U(rng));
  for (int i = 0; i < 3; ++i) c.x[i] = s.map_from_cam.t[i] + 0.02 * U(rng);
  for (int i = 3; i < 6; ++i) c.x[i] = at_zero ? 0.0 : 0.05 * U(rng);
  return c;
}

// The model's functions as R^6 -> R^m for one case, in any scalar type.
template <typename T>
std::vector<T> dual_model_outputs(const CentreCase& c, const T* x) {
  std::vector<T> out;
  T px[2];
  REQUIRE(refinement_detail::centre_pixel(x, c.R_ref, c.lamp, c.velocity, px));
  out.push_back(px[0]);
  out.push_back(px[1]);
  const Eigen::Matrix<T, 6, 1> q =
      detail::rim_conic_entries<T>(detail::rotation_from(x + 3, c.R_ref), Eigen::Matrix<T, 3, 1>(x[0], x[1], x[2]),
                                   c.lamp.center.cast<T>(), T(c.lamp.radius));
  for (int i = 0; i < 6; ++i) out.push_back(q[i]);
  const Eigen::Matrix3d R_sensor = c.lamp.centre->R_rel * c.R_ref;
  T g[2], yaw[1];
  detail::GravityPriorCost{&c.R_ref, R_sensor.transpose() * Eigen::Vector3d::UnitZ(), 300.0}(x, g);
  detail::YawPriorCost{&c.R_ref, R_sensor, 20.0}(x, yaw);
  out.push_back(g[0]);
  out.push_back(g[1]);
  out.push_back(yaw[0]);
  return out;
}

std::string dual_read_file(const std::string& path) {
  std::ifstream f(path);
  REQUIRE(f.good());
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

}  // namespace

TEST_CASE("dual: every operation's gradient matches central differences", "[dual]") {
  std::mt19937 rng(1601);
  std::uniform_real_distribution<double> U(0.2, 2.0);
  const double h = 1e-6;
  double worst = 0.0;
  for (int trial = 0; trial < 500; ++trial) {
    double x[3] = {U(rng), U(rng), U(rng)};
    // Away from the kinks (|x2 - 0.3|, |x0 - 1|) and the branches' switch points.
    if (std::abs(x[2] - 0.3) < 1e-3 || std::abs(x[0] - 1.0) < 1e-3 || std::abs(x[0] - x[1]) < 1e-3 ||
        std::abs(x[2] - 0.5) < 1e-3 || std::abs(x[2] - 1.0) < 1e-3)
      continue;
    Dual<3> d[3];
    for (int i = 0; i < 3; ++i) d[i] = Dual<3>(x[i], i);
    const Dual<3> y = dual_test_function(d);
    CHECK(std::abs(y.a - dual_test_function(x)) <= 1e-12 * (1.0 + std::abs(y.a)));
    for (int i = 0; i < 3; ++i) {
      double p[3] = {x[0], x[1], x[2]}, m[3] = {x[0], x[1], x[2]};
      p[i] += h;
      m[i] -= h;
      const double numeric = (dual_test_function(p) - dual_test_function(m)) / (2.0 * h);
      worst = std::max(worst, std::abs(y.v[i] - numeric) / std::max(1.0, std::abs(numeric)));
    }
  }
  // Central differences at h = 1e-6: truncation ~h^2 f''' and rounding ~eps / h, both ~1e-9.
  INFO("worst relative gradient error " << worst);
  CHECK(worst < 1e-7);
  // Comparisons see the value only; a constant has no gradient.
  CHECK(Dual<2>(1.0, 0) < Dual<2>(2.0, 1));
  CHECK(Dual<2>(1.0, 0) == Dual<2>(1.0, 1));
  CHECK(Dual<2>(3.0).v.isZero());
  CHECK_FALSE(detail::isfinite(Dual<2>(1.0) / Dual<2>(0.0, 0)));
}

TEST_CASE("dual: the refinement's model functions against central differences", "[dual][refinement]") {
  // centre_pixel (distortion, a moving camera's line pose), rim_conic_entries through
  // Exp, and the gravity and compass priors: the Dual<6> Jacobian against central
  // differences of the same code in double, at dtheta = 0 and away from it.
  std::mt19937 rng(1602);
  const double h = 1e-6;
  double worst = 0.0;
  for (int trial = 0; trial < 400; ++trial) {
    const CentreCase c = dual_centre_case(rng, trial % 2 == 0);
    Dual<6> xd[6];
    for (int i = 0; i < 6; ++i) xd[i] = Dual<6>(c.x[i], i);
    const std::vector<Dual<6>> y = dual_model_outputs(c, xd);
    const std::vector<double> y0 = dual_model_outputs(c, c.x.data());
    REQUIRE(y.size() == y0.size());
    for (int k = 0; k < 6; ++k) {
      std::array<double, 6> p = c.x, m = c.x;
      p[static_cast<std::size_t>(k)] += h;
      m[static_cast<std::size_t>(k)] -= h;
      const std::vector<double> yp = dual_model_outputs(c, p.data()), ym = dual_model_outputs(c, m.data());
      for (std::size_t j = 0; j < y.size(); ++j) {
        // The value is the double code's (up to the Jet-style quotient's rounding).
        CHECK(std::abs(y[j].a - y0[j]) <= 1e-12 * (1.0 + std::abs(y0[j])));
        const double numeric = (yp[j] - ym[j]) / (2.0 * h);
        const double scale = std::max(1.0, std::abs(numeric));
        worst = std::max(worst, std::abs(y[j].v[k] - numeric) / scale);
      }
    }
  }
  // Pixels ~1e3 and derivatives ~1e3 px/m, px/rad: rounding ~eps * 1e3 / h ~ 1e-7.
  INFO("worst Jacobian error " << worst);
  CHECK(worst < 1e-5);
}

#ifdef VLCLOC_HAVE_CERES
TEST_CASE("dual: the same bits as ceres::Jet on the model functions", "[dual][refinement]") {
  // Both backends differentiate the centre-only lamps with the same code: Dual (dense)
  // and ceres::Jet (Ceres) give identical values and gradients, and Exp is
  // ceres::AngleAxisToRotationMatrix's, so the survey and the Ceres backend keep their numbers.
  using Jet = ceres::Jet<double, 6>;
  std::mt19937 rng(1603);
  int compared = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const CentreCase c = dual_centre_case(rng, trial % 2 == 0);
    Dual<6> xd[6];
    Jet xj[6];
    for (int i = 0; i < 6; ++i) xd[i] = Dual<6>(c.x[i], i), xj[i] = Jet(c.x[i], i);
    const std::vector<Dual<6>> yd = dual_model_outputs(c, xd);
    const std::vector<Jet> yj = dual_model_outputs(c, xj);
    for (std::size_t j = 0; j < yd.size(); ++j) {
      CHECK(yd[j].a == yj[j].a);
      CHECK(yd[j].v == yj[j].v);
      ++compared;
    }
    Jet Rc[9];
    ceres::AngleAxisToRotationMatrix(xj + 3, ceres::RowMajorAdapter3x3(Rc));
    const Eigen::Matrix<Jet, 3, 3> Rv = detail::rotation_from_vector(xj + 3);
    for (int r = 0; r < 3; ++r)
      for (int col = 0; col < 3; ++col) {
        CHECK(Rv(r, col).a == Rc[3 * r + col].a);
        CHECK(Rv(r, col).v == Rc[3 * r + col].v);
      }
  }
  CHECK(compared == 400 * 11);
}
#endif

TEST_CASE("dual: the dense backend's sources include no Ceres header", "[dual][refinement]") {
  // Every file the dense refinement compiles, followed include by include inside the
  // project (src/ and include/), must not include a Ceres header: the refinement is
  // built without Ceres (the no-Ceres build, preset no-ceres, builds it; this checks
  // the same in every build).
  const std::string root = VLCLOC_SOURCE_DIR;
  const std::regex include_re(R"(^\s*#\s*include\s*([<"])([^>"]+)[>"])");
  std::vector<std::string> pending{"src/refinement.cpp", "src/refinement_prepare.cpp"};
  std::set<std::string> seen;
  while (!pending.empty()) {
    const std::string file = pending.back();
    pending.pop_back();
    if (!seen.insert(file).second) continue;
    std::istringstream in(dual_read_file(root + "/" + file));
    const std::string dir = file.substr(0, file.rfind('/') + 1);
    for (std::string line; std::getline(in, line);) {
      std::smatch m;
      if (!std::regex_search(line, m, include_re)) continue;
      const std::string name = m[2];
      INFO(file << ": " << line);
      CHECK(name.rfind("ceres", 0) != 0);
      if (m[1] == "\"")
        pending.push_back(dir + name);
      else if (name.rfind("vlcloc/", 0) == 0)
        pending.push_back("include/" + name);
    }
  }
  CHECK(seen.count("src/refinement_model.hpp") == 1);
  CHECK(seen.count("src/dual.hpp") == 1);
  CHECK(seen.count("src/pose_priors_ceres.hpp") == 0);
}
