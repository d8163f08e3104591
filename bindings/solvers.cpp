// Python bindings of include/vlcloc/solvers/*.hpp: the patent's two-lamp closed form, the exact gravity-aware closed
// forms, the lamp PnP and the centre-only solvers.
#include "bind.hpp"

#include <vlcloc/crlb.hpp>
#include <vlcloc/refinement.hpp>
#include <vlcloc/solvers/centres.hpp>
#include <vlcloc/solvers/exact.hpp>
#include <vlcloc/solvers/p3p.hpp>
#include <vlcloc/solvers/patent.hpp>
#include <vlcloc/solvers/pnp.hpp>
#include <vlcloc/solvers/up2p.hpp>

namespace vlcloc::python {

namespace {

std::vector<LampCentreObservation> centres_from(const py::sequence& seq) {
  std::vector<LampCentreObservation> out;
  out.reserve(py::len(seq));
  for (const auto& o : seq) out.push_back(o.cast<const LampCentreObservation&>());
  return out;
}

}  // namespace

void bind_solvers(py::module_& m) {
  // ---- Patent ------------------------------------------------------------------------
  py::enum_<PatentZPairing>(m, "PatentZPairing", "Which pairs of Z candidates S2.3 compares.")
      .value("ALL_PAIRS", PatentZPairing::kAllPairs, "all six pairs (the text read literally)")
      .value("CROSS_LAMPS", PatentZPairing::kCrossLamps, "only pairs with one value of each lamp");
  py::enum_<PatentRollConvention>(m, "PatentRollConvention", "Which ROLL the side rule of S3.5 reads.")
      .value("LEGACY_ORIENTATION_SENSOR", PatentRollConvention::kLegacyOrientationSensor,
             "ROLL = -getOrientation roll (the reading that works)")
      .value("GET_ORIENTATION", PatentRollConvention::kGetOrientation, "getOrientation's roll taken literally");

  py::class_<PatentLampObservation>(m, "PatentLampObservation", "One lamp as the patent's step S1 delivers it.")
      .def(py::init([](const Eigen::Vector2d& c, double a, const Eigen::Vector3d& p) {
             return PatentLampObservation{c, a, p};
           }),
           py::arg("ellipse_center_px") = Eigen::Vector2d(Eigen::Vector2d::Zero()), py::arg("semi_major_px") = 0.0,
           py::arg("lamp_position_m") = Eigen::Vector3d(Eigen::Vector3d::Zero()))
      .def_readwrite("ellipse_center_px", &PatentLampObservation::ellipse_center_px, "Ellipse centre (undistorted px).")
      .def_readwrite("semi_major_px", &PatentLampObservation::semi_major_px, "Semi-major axis a, pixels.")
      .def_readwrite("lamp_position_m", &PatentLampObservation::lamp_position_m, "Lamp (x, y, z) in the map.");

  py::class_<PatentProblem>(m, "PatentProblem", "Inputs of the patent's two-LED solver.")
      .def(py::init([](const std::array<PatentLampObservation, 2>& lamps, double r, double f, const Eigen::Vector2d& pp,
                       const PatentAngles& angles,
                       double north) { return PatentProblem{lamps, r, f, pp, angles, north}; }),
           py::arg("lamps"), py::arg("lamp_radius_m"), py::arg("focal_px"),
           py::arg("principal_point_px") = Eigen::Vector2d(Eigen::Vector2d::Zero()), py::arg("angles") = PatentAngles{},
           py::arg("map_north_rad") = 0.0, "lamps: a pair of PatentLampObservation.")
      .def_readwrite("lamps", &PatentProblem::lamps, "The two lamps (a copy; assign a pair to replace).")
      .def_readwrite("lamp_radius_m", &PatentProblem::lamp_radius_m, "r, metres.")
      .def_readwrite("focal_px", &PatentProblem::focal_px, "f, pixels.")
      .def_readwrite("principal_point_px", &PatentProblem::principal_point_px, "The patent's image centre.")
      .def_readwrite("angles", &PatentProblem::angles, "tilt, AZIMUTH, ROLL.")
      .def_readwrite("map_north_rad", &PatentProblem::map_north_rad, "Angle 3.");

  auto popt = py::class_<PatentOptions>(m, "PatentOptions", "Readings of the patent's ambiguous steps.");
  def_kwargs_init<PatentOptions>(popt);
  popt.def_readwrite("z_pairing", &PatentOptions::z_pairing)
      .def_readwrite("roll_convention", &PatentOptions::roll_convention)
      .def_readwrite("snap_when_circles_miss", &PatentOptions::snap_when_circles_miss,
                     "Use the circles' closest approach when they miss (not in the text).");

  py::class_<PatentSolution>(m, "PatentSolution", "Result of solve_two_led_patent, with the patent's intermediates.")
      .def_readonly("reason", &PatentSolution::reason)
      .def_property_readonly(
          "why", [](const PatentSolution& s) { return std::string(s.why); }, "The decision or the failure, in words.")
      .def_readonly("position_m", &PatentSolution::position_m, "Camera optical centre, map frame.")
      .def_readonly("h_px", &PatentSolution::h_px, "h11, h12, h21, h22.")
      .def_readonly("z_candidates_m", &PatentSolution::z_candidates_m, "Z1..Z4, below the lamp plane.")
      .def_readonly("chosen_pair", &PatentSolution::chosen_pair)
      .def_readonly("Z_m", &PatentSolution::Z_m, "Depth of the camera below the lamp plane.")
      .def_readonly("circle_radius_m", &PatentSolution::circle_radius_m)
      .def_readonly("intersections", &PatentSolution::intersections)
      .def_readonly("circles_missed", &PatentSolution::circles_missed)
      .def_readonly("left_index", &PatentSolution::left_index)
      .def_readonly("picked", &PatentSolution::picked)
      .def_readonly("angle4_rad", &PatentSolution::angle4_rad)
      .def_readonly("azimuth_minus_angle4_rad", &PatentSolution::azimuth_minus_angle4_rad)
      .def_property_readonly("ok", &PatentSolution::ok, "reason == Reason.OK")
      .def("__bool__", &PatentSolution::ok)
      .def("__repr__", [](const PatentSolution& s) {
        if (!s.ok()) return "PatentSolution(" + reason_name(s.reason) + ", why='" + s.why + "')";
        return "PatentSolution(OK, position=" + fmt_vec(s.position_m) + ", why='" + s.why + "')";
      });

  m.def("solve_two_led_patent", py::overload_cast<const PatentProblem&, const PatentOptions&>(&solve_two_led_patent),
        py::arg("problem"), py::arg("options") = PatentOptions{},
        "The closed-form two-LED + angle-sensor solver of patent CN111812585B as its text states it.");
  m.def(
      "solve_two_led_patent",
      [](const Eigen::Matrix3d& K, const py::sequence& obs, const AttitudeMeasurement& att, double map_north_rad,
         const PatentOptions& o) {
        const auto v = observations_from(obs);
        return solve_two_led_patent(K, v, att, map_north_rad, o);
      },
      py::arg("K"), py::arg("observations"), py::arg("attitude"), py::arg("map_north_rad") = 0.0,
      py::arg("options") = PatentOptions{},
      "The patent's solver on two lamps' conics and the sensor's attitude (it builds the PatentProblem).");

  // ---- Exact -------------------------------------------------------------------------
  auto eopt = py::class_<ExactOptions>(m, "ExactOptions", "Options of the exact closed-form solvers.");
  def_kwargs_init<ExactOptions>(eopt);
  eopt.def_readwrite("outlier_threshold_px", &ExactOptions::outlier_threshold_px)
      .def_readwrite("reject_outliers", &ExactOptions::reject_outliers)
      .def_readwrite("max_compass_disagreement_rad", &ExactOptions::max_compass_disagreement_rad,
                     "0 = no compass check.")
      .def_readwrite("compute_residual", &ExactOptions::compute_residual);

  py::class_<ExactSolution>(m, "ExactSolution", "Pose from an exact solver (or the PnP), with why it failed.")
      .def_readonly("reason", &ExactSolution::reason)
      .def_property_readonly("why", [](const ExactSolution& s) { return std::string(s.why); })
      .def_readonly("map_from_cam", &ExactSolution::map_from_cam, "Camera-to-map pose.")
      .def_readonly("residual_px", &ExactSolution::residual_px, "RMS conic reprojection over the lamps used.")
      .def_readonly("yaw_rad", &ExactSolution::yaw_rad)
      .def_readonly("compass_disagreement_rad", &ExactSolution::compass_disagreement_rad)
      .def_readonly("lamps_used", &ExactSolution::lamps_used)
      .def_readonly("inlier_mask", &ExactSolution::inlier_mask, "Bit i set: observation i was used.")
      .def_property_readonly("ok", &ExactSolution::ok)
      .def("__bool__", &ExactSolution::ok)
      .def("__repr__", [](const ExactSolution& s) {
        std::ostringstream os;
        os << "ExactSolution(" << reason_name(s.reason);
        if (s.ok())
          os << ", t=" << fmt_vec(s.map_from_cam.t) << ", yaw_rad=" << s.yaw_rad << ", residual_px=" << s.residual_px
             << ", lamps_used=" << s.lamps_used;
        if (!s.why.empty()) os << ", why='" << s.why << "'";
        os << ")";
        return os.str();
      });

  py::class_<LampRelative>(m, "LampRelative", "A lamp located relative to the camera, in the gravity frame.")
      .def_readonly("reason", &LampRelative::reason)
      .def_readonly("p_grav_m", &LampRelative::p_grav_m, "Lamp centre minus optical centre, gravity frame, metres.")
      .def_readonly("range_m", &LampRelative::range_m, "|p_grav_m|, metres.")
      .def_readonly("center_px", &LampRelative::center_px, "Image of the lamp centre (ideal pixels).")
      .def_readonly("weight", &LampRelative::weight)
      .def_property_readonly("ok", &LampRelative::ok);
  m.def(
      "locate_lamp_gravity",
      [](const Eigen::Matrix3d& K, const ImageConic& c, const Eigen::Matrix3d& R_grav_cam, double radius_m) {
        return locate_lamp_gravity(K, c, R_grav_cam, radius_m);
      },
      py::arg("K"), py::arg("conic"), py::arg("R_grav_cam"), py::arg("radius_m"),
      "Locates one lamp from its conic given the camera's tilt (R_grav_cam).");

  m.def(
      "solve_two_lamp_exact",
      [](const Eigen::Matrix3d& K, const py::sequence& obs, const AttitudeMeasurement& att, const ExactOptions& o) {
        const auto v = observations_from(obs);
        return solve_two_lamp_exact(K, v, att, o);
      },
      py::arg("K"), py::arg("observations"), py::arg("attitude"), py::arg("options") = ExactOptions{},
      "Exact pose from two lamps + gravity (yaw from the lamps, no mirror ambiguity); INVALID_INPUT unless "
      "exactly two observations are given.");
  m.def(
      "solve_multi_lamp_gravity",
      [](const Eigen::Matrix3d& K, const py::sequence& obs, const AttitudeMeasurement& att, const ExactOptions& o) {
        const auto v = observations_from(obs);
        return solve_multi_lamp_gravity(K, v, att, o);
      },
      py::arg("K"), py::arg("observations"), py::arg("attitude"), py::arg("options") = ExactOptions{},
      "Exact pose from N lamps + gravity with outlier rejection (n = 1 falls back to the compass).");
  m.def(
      "solve_one_lamp_compass",
      [](const Eigen::Matrix3d& K, const py::sequence& obs, const AttitudeMeasurement& att, const ExactOptions& o) {
        const auto v = observations_from(obs);
        return solve_one_lamp_compass(K, v, att, o);
      },
      py::arg("K"), py::arg("observations"), py::arg("attitude"), py::arg("options") = ExactOptions{},
      "Pose from one lamp + gravity + the compass yaw (a list of one observation).");

  auto pnpo = py::class_<PnpOptions>(m, "PnpOptions", "Options of solve_pnp_lamps.");
  def_kwargs_init<PnpOptions>(pnpo);
  pnpo.def_readwrite("exact", &PnpOptions::exact)
      .def_readwrite("outer_iterations", &PnpOptions::outer_iterations)
      .def_readwrite("gn_iterations", &PnpOptions::gn_iterations)
      .def_readwrite("refine", &PnpOptions::refine);
  m.def(
      "solve_pnp_lamps",
      [](const Eigen::Matrix3d& K, const py::sequence& obs, const PnpOptions& o) {
        const auto v = observations_from(obs);
        return solve_pnp_lamps(K, v, o);
      },
      py::arg("K"), py::arg("observations"), py::arg("options") = PnpOptions{},
      "6-DoF pose from >= 2 lamps' conics without an angle sensor.");

  // ---- Centre-only lamps (solvers/centres.hpp, p3p.hpp, up2p.hpp) -----------------------
  py::class_<LampCentreObservation>(
      m, "LampCentreObservation", "A lamp seen only as a point: its measured centre (ideal pixels), position, radius.")
      .def(py::init([](const Eigen::Vector2d& c, const Eigen::Vector3d& p, double r) {
             return LampCentreObservation{c, p, r};
           }),
           py::arg("center_px") = Eigen::Vector2d(Eigen::Vector2d::Zero()),
           py::arg("lamp_position_m") = Eigen::Vector3d(Eigen::Vector3d::Zero()), py::arg("lamp_radius_m") = 0.0,
           "lamp_radius > 0: center_px is the centre of the disk's image ellipse (corrected by the solvers); "
           "0: a point source.")
      .def_readwrite("center_px", &LampCentreObservation::center_px, "Measured centre, ideal (undistorted) pixels.")
      .def_readwrite("lamp_position_m", &LampCentreObservation::lamp_position_m, "Centre of the disk, map frame.")
      .def_readwrite("lamp_radius_m", &LampCentreObservation::lamp_radius_m, "Metres; 0 for a point source.")
      .def("__repr__", [](const LampCentreObservation& o) {
        std::ostringstream os;
        os << "LampCentreObservation(center_px=" << fmt_vec(o.center_px)
           << ", lamp_position=" << fmt_vec(o.lamp_position_m) << ", lamp_radius=" << o.lamp_radius_m << ")";
        return os.str();
      });
  py::class_<CentrePose>(m, "CentrePose", "One pose a centre solver found.")
      .def_readonly("map_from_cam", &CentrePose::map_from_cam, "Camera-to-map pose.")
      .def_readonly("residual_px", &CentrePose::residual_px, "RMS centre reprojection over the lamps used, ideal px.")
      .def_readonly("compass_disagreement_rad", &CentrePose::compass_disagreement_rad,
                    "up2p with a compass: solved yaw minus the compass's; 0 otherwise.");
  py::class_<CentreSolution>(m, "CentreSolution", "Every pose a centre solver found, best first, and why it failed.")
      .def_readonly("reason", &CentreSolution::reason)
      .def_property_readonly("why", [](const CentreSolution& s) { return std::string(s.why); })
      .def_property_readonly(
          "poses",
          [](const CentreSolution& s) { return std::vector<CentrePose>(s.poses.begin(), s.poses.begin() + s.count); },
          "The candidates, best first (also for AMBIGUOUS).")
      .def_property_readonly("best", &CentreSolution::best, "poses[0]: the answer when ok.")
      .def_readonly("inlier_mask", &CentreSolution::inlier_mask, "Bit i set: observation i was used.")
      .def_readonly("lamps_used", &CentreSolution::lamps_used)
      .def_property_readonly("ok", &CentreSolution::ok)
      .def("__bool__", &CentreSolution::ok)
      .def("__repr__", [](const CentreSolution& s) {
        std::ostringstream os;
        os << "CentreSolution(" << reason_name(s.reason) << ", poses=" << s.count;
        if (s.count > 0) os << ", t=" << fmt_vec(s.best().map_from_cam.t) << ", residual_px=" << s.best().residual_px;
        if (!s.why.empty()) os << ", why='" << s.why << "'";
        os << ")";
        return os.str();
      });
  auto p3po = py::class_<P3pOptions>(m, "P3pOptions", "Options of solve_p3p_centres.");
  def_kwargs_init<P3pOptions>(p3po);
  p3po.def_readwrite("outlier_threshold_px", &P3pOptions::outlier_threshold_px,
                     "n >= 4: a centre missing a hypothesis by more than this (ideal px) is not its inlier.")
      .def_readwrite("max_triples", &P3pOptions::max_triples)
      .def_readwrite("gn_iterations", &P3pOptions::gn_iterations)
      .def_readwrite("bias_rounds", &P3pOptions::bias_rounds, "Rounds of the ellipse-centre correction.");
  auto up2po = py::class_<Up2pOptions>(m, "Up2pOptions", "Options of solve_up2p_centres.");
  def_kwargs_init<Up2pOptions>(up2po);
  up2po.def_readwrite("bias_rounds", &Up2pOptions::bias_rounds, "Rounds of the ellipse-centre correction.")
      .def_readwrite("max_compass_disagreement_rad", &Up2pOptions::max_compass_disagreement_rad,
                     "0 = no compass check.");
  m.def(
      "solve_p3p_centres",
      [](const Eigen::Matrix3d& K, const py::sequence& obs, const P3pOptions& o) {
        const auto v = centres_from(obs);
        return solve_p3p_centres(K, v, o);
      },
      py::arg("K"), py::arg("observations"), py::arg("options") = P3pOptions{},
      "6-DoF pose from >= 3 lamp centres, no attitude: every pose with its error (AMBIGUOUS: three centres "
      "fit several).");
  m.def(
      "solve_up2p_centres",
      [](const Eigen::Matrix3d& K, const py::sequence& obs, const AttitudeMeasurement& att, const Up2pOptions& o) {
        const auto v = centres_from(obs);
        return solve_up2p_centres(K, v, att, o);
      },
      py::arg("K"), py::arg("observations"), py::arg("attitude"), py::arg("options") = Up2pOptions{},
      "Pose from two lamp centres + gravity (upright two-point); the compass picks between two solutions.");
  m.def("lamp_image_center_px", &lamp_image_center_px, py::arg("K"), py::arg("map_from_cam"),
        py::arg("lamp_position_m"), py::arg("radius_m"),
        "Centre of a horizontal disk's image ellipse (ideal px); the centre's own image for radius 0; None when "
        "the disk is not wholly in front of the camera.");
  m.def(
      "centre_reprojection_residual_px",
      [](const Eigen::Matrix3d& K, const Pose& p, const py::sequence& obs) {
        const auto v = centres_from(obs);
        return centre_reprojection_residual_px(K, p, v);
      },
      py::arg("K"), py::arg("map_from_cam"), py::arg("observations"),
      "RMS miss (ideal px) of the predicted centres (the model of lamp_image_center_px); inf if none can be "
      "evaluated.");

  m.def(
      "conic_reprojection_residual_px",
      [](const Eigen::Matrix3d& K, const Pose& p, const LampObservation& o) {
        return conic_reprojection_residual_px(K, p, o);
      },
      py::arg("K"), py::arg("map_from_cam"), py::arg("observation"),
      "RMS distance (px) of the predicted disk rim to the observed conic (inf when it cannot be evaluated).");
}

}  // namespace vlcloc::python
