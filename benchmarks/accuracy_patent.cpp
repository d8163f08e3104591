// Measures the patent solver (CN111812585B) on exact synthetic observations and
// prints the markdown tables of docs/patent-solver.md.
//   build/bench/benchmarks/accuracy_patent [N]
// Observations: ellipses from the exact disk -> conic projection of random scenes
// (tests/support/scenes.hpp): camera 1-3 m below the lamps, tilt 0-30 degrees, lamp
// spacing 0.5-2 m, both lamps fully inside a 1920x1080 image (f = 1400 px).
#include <vlcloc/solvers/patent.hpp>

#include <support/scenes.hpp>

#include <cstdio>
#include <cstdlib>
#include <map>
#include <random>
#include <string>

using namespace vlcloc;

namespace {
constexpr double kNorth = 0.3;

struct Bin {
  int n = 0, ok = 0, ambiguous = 0, no_intersection = 0, other = 0, side_right = 0;
  std::vector<double> err, err_right_side, z_err;
  void add(const testing::Scene& s, const PatentSolution& sol) {
    ++n;
    if (!sol.ok()) {
      if (sol.reason == Reason::kAmbiguous) ++ambiguous;
      else if (sol.reason == Reason::kNoIntersection) ++no_intersection;
      else ++other;
      return;
    }
    ++ok;
    const Eigen::Vector3d& t = s.map_from_cam.t;
    err.push_back((sol.position_m - t).norm());
    z_err.push_back(std::abs(sol.position_m.z() - t.z()));
    const double e0 = (sol.intersections[0] - t.head<2>()).norm(), e1 = (sol.intersections[1] - t.head<2>()).norm();
    const int best = e0 < e1 ? 0 : 1;
    if (sol.picked == best) ++side_right;
    err_right_side.push_back(Eigen::Vector3d(sol.intersections[best].x() - t.x(), sol.intersections[best].y() - t.y(),
                                             sol.position_m.z() - t.z())
                                 .norm());
  }
  void row(const std::string& label) const {
    const auto pct = [this](int k) { return n ? 100.0 * k / n : 0.0; };
    std::printf("| %s | %d | %.1f%% | %.1f%% | %.1f%% | %.1f%% | %.0f | %.0f | %.0f | %.0f | %.0f |\n", label.c_str(), n,
                pct(ok), pct(ambiguous), pct(no_intersection), ok ? 100.0 * side_right / ok : 0.0,
                1e3 * testing::percentile(err, 0.5), 1e3 * testing::percentile(err, 0.9),
                1e3 * testing::percentile(err, 1.0), 1e3 * testing::percentile(err_right_side, 0.5),
                1e3 * testing::percentile(z_err, 0.5));
  }
};

void header(const char* first) {
  std::printf("| %s | scenes | solved | ROLL=0 | circles miss | side right | median mm | p90 mm | max mm | median mm if side right | median Z err mm |\n", first);
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
}

}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 20000;
  std::mt19937 rng(2024);
  std::map<int, Bin> by_tilt;
  std::map<std::string, Bin> by_kind, by_option;
  using TK = testing::SceneOptions::TiltKind;
  const std::pair<TK, const char*> kinds[] = {{TK::kAny, "any direction"}, {TK::kRollOnly, "roll only"}, {TK::kPitchOnly, "pitch only"}};
  for (const auto& [kind, name] : kinds) {
    testing::SceneOptions o;
    o.tilt_kind = kind;
    for (int i = 0; i < n; ++i) {
      const auto s = testing::random_scene(rng, o);
      auto p = testing::patent_problem_of(s, kNorth);
      if (kind == TK::kPitchOnly) p.angles.roll_rad = 0.0;  // exactly what a pitch-only tilt means
      const auto sol = solve_two_led_patent(p);
      by_kind[name].add(s, sol);
      if (kind != TK::kAny) continue;
      const double tilt_deg = rad_to_deg(p.angles.tilt_rad);
      by_tilt[std::min(5, static_cast<int>(tilt_deg / 5.0))].add(s, sol);
      PatentOptions cross;
      cross.z_pairing = PatentZPairing::kCrossLamps;
      PatentOptions literal;
      literal.roll_convention = PatentRollConvention::kGetOrientation;
      PatentOptions snap;
      snap.snap_when_circles_miss = true;
      by_option["default (all six pairs, legacy ROLL)"].add(s, sol);
      by_option["Z from cross-lamp pairs only"].add(s, solve_two_led_patent(p, cross));
      by_option["ROLL with getOrientation's sign"].add(s, solve_two_led_patent(p, literal));
      by_option["snap when circles miss"].add(s, solve_two_led_patent(p, snap));
    }
  }
  std::printf("### By tilt (tilt in any direction, %d scenes)\n\n", n);
  header("tilt");
  for (const auto& [b, bin] : by_tilt) bin.row(std::to_string(5 * b) + "-" + std::to_string(5 * b + 5) + "°");
  std::printf("\n### By kind of tilt (0-30°, %d scenes each)\n\n", n);
  header("tilt kind");
  for (const auto& [name, bin] : by_kind) bin.row(name);
  std::printf("\n### Readings of the ambiguous steps (tilt in any direction)\n\n");
  header("option");
  for (const auto& [name, bin] : by_option) bin.row(name);
  return 0;
}
