"""Solvers on exact simulated scenes (conics from disk_image_conic, rim points projected with numpy)."""

import numpy as np
import pytest

import vlcloc
from conftest import upward_pose

K = np.array([[1200.0, 0.0, 640.0], [0.0, 1200.0, 360.0], [0.0, 0.0, 1.0]])
CAM = vlcloc.Camera(width=1280, height=720, K=K, line_time_s=2e-5)
LAMPS = np.array([[0.0, 0.0, 3.0], [1.2, 0.1, 3.0], [0.3, 1.0, 3.0], [1.0, 0.9, 3.05]])
RADIUS = 0.075


def observe(pose, lamps=LAMPS, rim_points=0):
    obs = []
    for c in lamps:
        conic = vlcloc.disk_image_conic(K, pose, c, RADIUS)
        rim = None
        if rim_points:
            th = np.linspace(0, 2 * np.pi, rim_points, endpoint=False)
            X = c + RADIUS * np.column_stack([np.cos(th), np.sin(th), np.zeros_like(th)])
            px = (K @ ((X - pose.t) @ pose.R).T).T
            rim = px[:, :2] / px[:, 2:]
        obs.append(vlcloc.LampObservation(conic, c, RADIUS, rim))
    return obs


def random_poses(n, seed):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        yield upward_pose([rng.uniform(0.3, 0.9), rng.uniform(0.2, 0.7), rng.uniform(0.8, 1.6)],
                          rng.uniform(-np.pi, np.pi), rng.uniform(-0.15, 0.15), rng.uniform(-0.15, 0.15))


def test_two_lamp_exact_recovers_the_pose():
    for pose in random_poses(100, 10):
        a, b = observe(pose, LAMPS[:2])
        att = vlcloc.AttitudeMeasurement(R_map_cam=pose.R)
        s = vlcloc.solve_two_lamp_exact(K, [a, b], att)
        assert s.ok and s.reason == vlcloc.Reason.OK and s
        np.testing.assert_allclose(s.map_from_cam.t, pose.t, atol=1e-7)
        np.testing.assert_allclose(s.map_from_cam.R, pose.R, atol=1e-9)
        assert s.lamps_used == 2 and s.inlier_mask == 3
        assert s.residual_px < 1e-6
    assert "ExactSolution(Reason.OK" in repr(s)


def test_failures_are_values_not_exceptions():
    pose = next(random_poses(1, 11))
    a, b = observe(pose, LAMPS[:2])
    same = vlcloc.solve_two_lamp_exact(K, [a, a], vlcloc.AttitudeMeasurement(R_map_cam=pose.R))
    assert not same.ok and same.reason == vlcloc.Reason.DEGENERATE_GEOMETRY
    assert same.why == "the two lamps coincide"
    bad_att = vlcloc.solve_two_lamp_exact(K, [a, b], vlcloc.AttitudeMeasurement(R_map_cam=2 * np.eye(3)))
    assert bad_att.reason == vlcloc.Reason.INVALID_INPUT and "rotation" in bad_att.why
    assert vlcloc.solve_pnp_lamps(K, [a]).reason == vlcloc.Reason.NOT_ENOUGH_LAMPS
    assert vlcloc.solve_multi_lamp_gravity(K, [], vlcloc.AttitudeMeasurement()).reason == vlcloc.Reason.NOT_ENOUGH_LAMPS
    assert vlcloc.Reason.NOT_ENOUGH_LAMPS.text == "not enough lamps"


def test_multi_lamp_gravity_rejects_a_wrong_lamp():
    pose = next(random_poses(1, 12))
    obs = observe(pose)
    obs[3].lamp_position_m = obs[3].lamp_position_m + np.array([0.5, 0.0, 0.0])  # misidentified lamp
    s = vlcloc.solve_multi_lamp_gravity(K, obs, vlcloc.AttitudeMeasurement(R_map_cam=pose.R))
    assert s.ok and s.lamps_used == 3 and s.inlier_mask == 0b0111
    np.testing.assert_allclose(s.map_from_cam.t, pose.t, atol=1e-6)


def test_one_led_compass_and_pnp():
    for pose in random_poses(20, 13):
        obs = observe(pose)
        one = vlcloc.solve_one_lamp_compass(K, obs[:1], vlcloc.AttitudeMeasurement(R_map_cam=pose.R))
        assert one.ok
        np.testing.assert_allclose(one.map_from_cam.t, pose.t, atol=1e-6)
        pnp = vlcloc.solve_pnp_lamps(K, obs, vlcloc.PnpOptions(gn_iterations=15))
        assert pnp.ok
        np.testing.assert_allclose(pnp.map_from_cam.t, pose.t, atol=1e-4)
        pnp2 = vlcloc.solve_pnp_lamps(K, obs[:2])  # two lamps: their common conic normal is up
        assert pnp2.ok
        np.testing.assert_allclose(pnp2.map_from_cam.t, pose.t, atol=1e-6)


def test_patent_solver_on_a_level_camera():
    # Level camera: the patent's approximations (ellipse centre = lamp centre image) are exact up to
    # the lamps' off-axis foreshortening, so it lands within centimetres.
    pose = upward_pose([0.6, 0.3, 1.5], 0.4, 0.0, 0.0)
    obs = []
    for c in LAMPS[:2]:
        e = vlcloc.ellipse_from_conic(vlcloc.disk_image_conic(K, pose, c, RADIUS))
        obs.append(vlcloc.PatentLampObservation(e.center_px, e.semi_major_px, c))
    R_enu_cam = vlcloc.enu_from_map(0.0) @ pose.R
    angles = vlcloc.patent_angles_from_attitude(R_enu_cam)
    angles.roll_rad = 0.01  # the side rule needs a sign of ROLL
    prob = vlcloc.PatentProblem(lamps=(obs[0], obs[1]), lamp_radius_m=RADIUS, focal_px=1200.0,
                                principal_point_px=[640.0, 360.0], angles=angles)
    s = vlcloc.solve_two_led_patent(prob, vlcloc.PatentOptions(snap_when_circles_miss=True))
    assert s.reason in (vlcloc.Reason.OK,)
    assert abs(s.position_m[2] - pose.t[2]) < 0.05
    assert len(s.z_candidates_m) == 4 and s.why
    assert "PatentSolution(" in repr(s)


def test_options_take_keywords():
    o = vlcloc.ExactOptions(outlier_threshold_px=3.0, reject_outliers=False)
    assert o.outlier_threshold_px == 3.0 and not o.reject_outliers and o.compute_residual
    with pytest.raises(AttributeError):
        vlcloc.ExactOptions(no_such_field=1)
    lo = vlcloc.LocalizerOptions(solver=vlcloc.SolverChoice.EXACT, use_tracking=False)
    lo.decoder.min_radius_px = 6.0  # nested options are edited in place
    assert lo.decoder.min_radius_px == 6.0 and lo.solver == vlcloc.SolverChoice.EXACT


def test_refinement_from_a_perturbed_start():
    rng = np.random.default_rng(14)
    pose = next(random_poses(1, 14))
    obs = observe(pose, LAMPS[:3], rim_points=32)
    for o in obs:
        o.rim_points_px = o.rim_points_px + rng.normal(0, 0.3, o.rim_points_px.shape)
    start = vlcloc.Pose(R=pose.R, t=pose.t + np.array([0.03, -0.02, 0.02]))
    att = vlcloc.AttitudeMeasurement(R_map_cam=pose.R)
    r = vlcloc.refine_pose(CAM, obs, start, att)
    assert r.reason == vlcloc.Reason.OK, r.why
    assert np.linalg.norm(r.map_from_cam.t - pose.t) < 0.01
    assert r.final_cost <= r.initial_cost and r.has_covariance
    assert r.covariance.shape == (6, 6)
    bound = vlcloc.pose_crlb(CAM, LAMPS[:3], RADIUS, pose, 32, 0.3, att)
    assert bound.ok and bound.position_rmse_bound_m > 0


@pytest.mark.skipif(not vlcloc.refinement_backend_available(vlcloc.RefinementBackend.CERES),
                    reason="built without Ceres")
def test_refinement_backends_and_options():
    rng = np.random.default_rng(16)
    pose = next(random_poses(1, 16))
    obs = observe(pose, LAMPS[:2], rim_points=64)
    for o in obs:
        o.rim_points_px = o.rim_points_px + rng.normal(0, 0.3, o.rim_points_px.shape)
    start = vlcloc.Pose(R=pose.R, t=pose.t + np.array([0.01, 0.01, -0.01]))
    att = vlcloc.AttitudeMeasurement(R_map_cam=pose.R)
    results = []
    for backend in (vlcloc.RefinementBackend.DENSE, vlcloc.RefinementBackend.CERES):
        o = vlcloc.RefinementOptions(backend=backend, function_tolerance=1e-10, parameter_tolerance=1e-10,
                                     prior_bound_probability=1e-6)
        assert o.backend == backend and o.prior_bound_probability == 1e-6
        r = vlcloc.refine_pose(CAM, obs, start, att, o)
        assert r.reason == vlcloc.Reason.OK, r.why
        results.append(r.map_from_cam.t)
    # Both backends minimise the same objective: the same optimum.
    assert np.linalg.norm(results[0] - results[1]) < 1e-6
    bad = vlcloc.refine_pose(CAM, obs, start, att, vlcloc.RefinementOptions(prior_bound_probability=0.0))
    assert bad.reason == vlcloc.Reason.INVALID_INPUT and bad.why


def test_refinement_unavailable_is_a_value():
    assert vlcloc.refinement_backend_available(vlcloc.RefinementBackend.DENSE)
    if vlcloc.refinement_backend_available(vlcloc.RefinementBackend.CERES):
        pytest.skip("built with Ceres")
    o = vlcloc.RefinementOptions(backend=vlcloc.RefinementBackend.CERES)
    r = vlcloc.refine_pose(CAM, observe(next(random_poses(1, 15)), rim_points=8), vlcloc.Pose(), None, o)
    assert r.reason == vlcloc.Reason.UNAVAILABLE
    assert "without Ceres" in r.why


def centres_of(pose, lamps=LAMPS, radius=RADIUS):
    """Lamps seen only as points: the centres of their exact image ellipses (the conic's centre)."""
    return [vlcloc.LampCentreObservation(vlcloc.ellipse_from_conic(vlcloc.disk_image_conic(K, pose, c, radius)).center_px,
                                         c, radius) for c in lamps]


def test_p3p_centres_recovers_the_pose_without_attitude():
    for pose in random_poses(50, 20):
        obs = centres_of(pose)
        s = vlcloc.solve_p3p_centres(K, obs)
        assert s.ok and s and s.lamps_used == 4 and s.inlier_mask == 15
        np.testing.assert_allclose(s.best.map_from_cam.t, pose.t, atol=1e-8)
        np.testing.assert_allclose(s.best.map_from_cam.R, pose.R, atol=1e-8)
        assert s.best.residual_px < 1e-6 and len(s.poses) >= 1
        assert vlcloc.centre_reprojection_residual_px(K, pose, obs) < 1e-9
    assert "CentreSolution(Reason.OK" in repr(s)
    # Three centres: every pose that fits comes back; the truth is among them.
    s3 = vlcloc.solve_p3p_centres(K, centres_of(pose, LAMPS[:3]), vlcloc.P3pOptions(max_triples=10))
    assert s3.reason in (vlcloc.Reason.OK, vlcloc.Reason.AMBIGUOUS)
    assert min(np.linalg.norm(p.map_from_cam.t - pose.t) for p in s3.poses) < 1e-8
    assert vlcloc.solve_p3p_centres(K, obs[:2]).reason == vlcloc.Reason.NOT_ENOUGH_LAMPS


def test_up2p_centres_with_gravity_and_a_wrong_compass():
    for pose in random_poses(50, 21):
        a, b = centres_of(pose, LAMPS[:2])
        att = vlcloc.AttitudeMeasurement(R_map_cam=vlcloc.rot_z(0.2) @ pose.R)
        s = vlcloc.solve_up2p_centres(K, [a, b], att)
        assert s.ok and len(s.poses) == 1
        np.testing.assert_allclose(s.best.map_from_cam.t, pose.t, atol=1e-8)
        assert s.best.compass_disagreement_rad == pytest.approx(-0.2, abs=1e-9)
    same = vlcloc.solve_up2p_centres(K, [a, a], att, vlcloc.Up2pOptions(bias_rounds=2))
    assert same.reason == vlcloc.Reason.DEGENERATE_GEOMETRY and same.why


def test_lamp_image_center_and_centre_fields():
    pose = next(random_poses(1, 22))
    c0 = vlcloc.lamp_image_center_px(K, pose, LAMPS[0], 0.0)
    px = K @ (pose.R.T @ (LAMPS[0] - pose.t))
    np.testing.assert_allclose(c0, px[:2] / px[2], atol=1e-9)
    c1 = vlcloc.lamp_image_center_px(K, pose, LAMPS[0], RADIUS)
    e = vlcloc.ellipse_from_conic(vlcloc.disk_image_conic(K, pose, LAMPS[0], RADIUS))
    np.testing.assert_allclose(c1, e.center_px, atol=1e-7)
    o = vlcloc.LampObservation(lamp_position_m=LAMPS[0], lamp_radius_m=RADIUS)
    assert o.center_px is None
    o.center_px = c1
    np.testing.assert_allclose(o.center_px, c1)
    assert vlcloc.RefinementOptions(center_sigma_px=0.7).center_sigma_px == 0.7
    assert vlcloc.LocalizationMethod.PNP_CENTRES.text == "pnp-centres"
    assert vlcloc.LocalizationMethod.UP2P_CENTRES.text == "up2p-centres-gravity"
    assert vlcloc.LocalizationMethod.MIXED_CONICS_CENTRES.text == "mixed-conics-centres"


def test_refinement_with_centre_only_lamps():
    pose = next(random_poses(1, 23))
    obs = observe(pose, rim_points=80)
    for o, c in zip(obs[2:], centres_of(pose, LAMPS[2:])):
        o.rim_points_px = np.zeros((0, 2))
        o.center_px = c.center_px  # an undistorted camera: raw = ideal pixels
    start = vlcloc.Pose(R=vlcloc.rot_z(0.01) @ pose.R, t=pose.t + np.array([0.01, -0.01, 0.005]))
    r = vlcloc.refine_pose(CAM, obs, start, None)
    assert r.reason == vlcloc.Reason.OK, r.why
    assert r.centres_used == 2
    np.testing.assert_allclose(r.map_from_cam.t, pose.t, atol=1e-6)
