"""Geometry round trips against independent numpy constructions."""

import numpy as np
import pytest

import vlcloc
from conftest import rotation_from_euler, upward_pose

K = np.array([[1400.0, 0.0, 960.0], [0.0, 1410.0, 540.0], [0.0, 0.0, 1.0]])
D = np.array([0.08, -0.15, 0.001, -0.0008, 0.05, 0.0, 0.0, 0.0])


def distort_numpy(xn, d):
    """OpenCV's radial-tangential model, written out from its documentation."""
    x, y = xn
    r2 = x * x + y * y
    radial = (1 + d[0] * r2 + d[1] * r2**2 + d[4] * r2**3) / (1 + d[5] * r2 + d[6] * r2**2 + d[7] * r2**3)
    xd = x * radial + 2 * d[2] * x * y + d[3] * (r2 + 2 * x * x)
    yd = y * radial + d[2] * (r2 + 2 * y * y) + 2 * d[3] * x * y
    return np.array([xd, yd])


def test_camera_fields_and_repr():
    cam = vlcloc.Camera(width=1920, height=1080, K=K, distortion=D[:5], line_time_s=1.5e-5)
    assert cam.fx == 1400.0 and cam.cy == 540.0
    np.testing.assert_array_equal(cam.distortion, D)  # padded to 8
    assert cam.has_distortion and cam.line_count == 1080
    assert cam.validate() is None
    assert "Camera(width=1920" in repr(cam)
    bad = vlcloc.Camera(width=0, height=10, K=K)
    assert bad.validate() == "image size must be positive"
    with pytest.raises(ValueError):
        vlcloc.Camera(distortion=np.zeros(9))


def test_project_matches_numpy_model():
    cam = vlcloc.Camera(width=1920, height=1080, K=K, distortion=D)
    rng = np.random.default_rng(1)
    X = np.column_stack([rng.uniform(-1, 1, 200), rng.uniform(-0.6, 0.6, 200), rng.uniform(1.5, 4, 200)])
    px, ok = cam.project_points(X)
    assert ok.all()
    for i in range(len(X)):
        xd = distort_numpy(X[i, :2] / X[i, 2], D)
        expected = K[:2, :2] @ xd + K[:2, 2]
        np.testing.assert_allclose(px[i], expected, atol=1e-9)
        np.testing.assert_allclose(cam.project(X[i]), expected, atol=1e-9)
    # Behind the camera: no value, not NaN.
    assert cam.project(np.array([0.0, 0.0, -1.0])) is None
    px, ok = cam.project_points(np.array([[0.0, 0.0, -1.0]]))
    assert not ok[0] and np.isfinite(px).all()


def test_undistort_round_trip():
    cam = vlcloc.Camera(width=1920, height=1080, K=K, distortion=D)
    rng = np.random.default_rng(2)
    for _ in range(100):
        xn = rng.uniform(-0.5, 0.5, 2)
        px = K[:2, :2] @ distort_numpy(xn, D) + K[:2, 2]
        np.testing.assert_allclose(cam.undistort_to_normalized(px), xn, atol=1e-9)
        np.testing.assert_allclose(cam.undistort_pixel(px), K[:2, :2] @ xn + K[:2, 2], atol=1e-6)
    assert cam.undistort_pixel(np.array([np.nan, 1.0])) is None


def test_pose_quaternion_is_wxyz():
    # 90 degrees about z: q = [cos 45, 0, 0, sin 45] in [w, x, y, z].
    R = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    p = vlcloc.Pose(R=R, t=[1.0, 2.0, 3.0])
    q = p.quaternion()
    np.testing.assert_allclose(np.abs(q), [np.sqrt(0.5), 0, 0, np.sqrt(0.5)], atol=1e-12)
    assert q[0] * q[3] > 0  # same sign: +90 deg
    back = vlcloc.Pose.from_quaternion(q, p.t)
    np.testing.assert_allclose(back.R, R, atol=1e-12)
    X = np.array([0.3, -0.2, 1.0])
    np.testing.assert_allclose(p.to_map(X), R @ X + p.t)
    np.testing.assert_allclose(p.to_camera(p.to_map(X)), X, atol=1e-12)
    assert "Pose(t=[1, 2, 3]" in repr(p)
    with pytest.raises(ValueError):
        vlcloc.Pose.from_quaternion([0, 0, 0, 0], [0, 0, 0])
    # A rigid transform: composition (@) and inverse against 4x4 matrices.
    other = vlcloc.Pose.from_quaternion([0.9, 0.1, -0.3, 0.2], [-1.0, 0.5, 2.0])

    def h(pose):
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = pose.R, pose.t
        return T

    np.testing.assert_allclose(h(p @ other), h(p) @ h(other), atol=1e-12)
    np.testing.assert_allclose(h(p.inverse()), np.linalg.inv(h(p)), atol=1e-12)


def test_ellipse_conic_round_trip():
    rng = np.random.default_rng(3)
    for _ in range(200):
        a = rng.uniform(5, 200)
        e = vlcloc.Ellipse(center_px=rng.uniform(0, 1000, 2), semi_major_px=a, semi_minor_px=a * rng.uniform(0.2, 0.99),
                           angle_rad=rng.uniform(0, np.pi))
        c = vlcloc.conic_from_ellipse(e)
        assert abs(np.linalg.norm(c.C) - 1.0) < 1e-12
        for th in np.linspace(0, 2 * np.pi, 7):
            assert abs(vlcloc.sampson_distance(c, e.point_at(th))) < 1e-6
        assert c.evaluate(e.center_px) < 0
        back = vlcloc.ellipse_from_conic(c)
        np.testing.assert_allclose(back.center_px, e.center_px, atol=1e-6)
        assert back.semi_major_px == pytest.approx(e.semi_major_px, rel=1e-9)
        assert back.semi_minor_px == pytest.approx(e.semi_minor_px, rel=1e-9)
        assert back.angle_rad == pytest.approx(e.angle_rad, abs=1e-7)
    # A hyperbola is not an ellipse: None, not an exception.
    assert vlcloc.ellipse_from_conic(vlcloc.ImageConic(np.diag([1.0, -1.0, -1.0]))) is None


def test_disk_image_conic_against_projected_rim():
    rng = np.random.default_rng(4)
    for _ in range(200):
        pose = upward_pose(rng.uniform(-1, 1, 3), rng.uniform(-np.pi, np.pi), rng.uniform(-0.3, 0.3),
                           rng.uniform(-0.3, 0.3))
        centre = pose.t + np.array([rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(1.2, 2.5)])
        r = rng.uniform(0.03, 0.15)
        conic = vlcloc.disk_image_conic(K, pose, centre, r)
        assert conic is not None
        th = np.linspace(0, 2 * np.pi, 24, endpoint=False)
        rim = centre + r * np.column_stack([np.cos(th), np.sin(th), np.zeros_like(th)])
        Xc = (rim - pose.t) @ pose.R  # R^T (X - t), row-wise
        px = (K @ Xc.T).T
        px = px[:, :2] / px[:, 2:]
        d = vlcloc.sampson_distances(conic, px)
        assert np.abs(d).max() < 1e-6
        # The image of the centre is the pole of the vanishing line of the ceiling's planes.
        n_cam = pose.R.T @ np.array([0.0, 0.0, 1.0])
        centre_px = K @ (pose.R.T @ (centre - pose.t))
        np.testing.assert_allclose(vlcloc.pole(conic, vlcloc.vanishing_line(K, n_cam)),
                                   centre_px[:2] / centre_px[2], atol=1e-6)
    # Camera in the disk's plane: None.
    assert vlcloc.disk_image_conic(K, vlcloc.Pose(), np.array([1.0, 0.0, 0.0]), 0.1) is None


def test_fit_conic_direct():
    e = vlcloc.Ellipse(center_px=[400.0, 300.0], semi_major_px=60.0, semi_minor_px=35.0, angle_rad=0.4)
    pts = np.array([e.point_at(t) for t in np.linspace(0, 2 * np.pi, 40, endpoint=False)])
    c = vlcloc.fit_conic_direct(pts)
    fit = vlcloc.ellipse_from_conic(c)
    np.testing.assert_allclose(fit.center_px, e.center_px, atol=1e-6)
    assert fit.semi_major_px == pytest.approx(60.0, rel=1e-8)
    assert vlcloc.fit_conic_direct(pts[:4]) is None  # too few points
    with pytest.raises(ValueError):
        vlcloc.fit_conic_direct(np.zeros((5, 3)))


def test_attitude_conventions():
    north = np.deg2rad(30.0)
    np.testing.assert_allclose(vlcloc.enu_from_map(north), vlcloc.rot_z(-north))
    np.testing.assert_allclose(vlcloc.rot_x(0.3), rotation_from_euler(0, 0, 0.3), atol=1e-15)
    # The map's +Y axis points at bearing map_north.
    y_enu = vlcloc.enu_from_map(north) @ np.array([0.0, 1.0, 0.0])
    assert vlcloc.bearing_enu(y_enu) == pytest.approx(north)
    assert vlcloc.wrap_pi(3 * np.pi) == pytest.approx(np.pi)
    R = rotation_from_euler(0.7, 0.1, -0.2)
    angles = vlcloc.patent_angles_from_attitude(R)
    np.testing.assert_allclose(vlcloc.attitude_from_patent_angles(angles), R, atol=1e-12)
    assert angles.tilt_rad == pytest.approx(np.arccos(abs(R[2, 2])))
    back = vlcloc.DeviceMounting.back_camera()
    np.testing.assert_allclose(back.R_dev_cam, np.diag([1.0, -1.0, -1.0]))


def test_led_map_and_observation():
    lamps = [vlcloc.Lamp("A", [0, 0, 3], 0.07, 1800, 0.4), vlcloc.Lamp(id="B", position_m=[1, 0, 3], radius_m=0.07,
                                                                        frequency_hz=2600, duty_cycle=0.6)]
    m = vlcloc.LedMap(lamps, map_north_rad=0.5)
    assert len(m) == 2 and m.index_of("B") == 1 and m.index_of("C") is None
    assert m.find("A").frequency_hz == 1800 and m.validate() is None
    m.lamps = lamps + [vlcloc.Lamp("A", [2, 0, 3], 0.07, 3000, 0.5)]
    assert "duplicate id A" in m.validate()
    assert "radius" in vlcloc.Lamp("X", [0, 0, 0], -1.0, 100.0, 0.5).validate()
    o = vlcloc.LampObservation(lamp_position_m=[1, 2, 3], lamp_radius_m=0.1, rim_points_px=np.ones((7, 2)))
    assert o.rim_points_px.shape == (7, 2)
    o.rim_points_px = np.zeros((0, 2))
    assert o.rim_points_px.shape == (0, 2)
    assert "rim_points=0" in repr(o)
