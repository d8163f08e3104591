"""The time model from Python: ReadoutMotion, readout_rotation_from_imu, the
Localizer's per_line_motion options and refine_pose(motion=...)."""
import math

import numpy as np
import pytest

import vlcloc as v


def test_readout_motion_fields_and_rotation():
    m = v.ReadoutMotion(velocity_mps=np.array([1.0, 0.0, 0.0]))
    assert not m.still() and m.valid()
    assert v.ReadoutMotion().still()
    m.rotation_tau_s = [0.0, 0.01]
    c, s = math.cos(0.005), math.sin(0.005)
    m.rotation = [np.array([1.0, 0.0, 0.0, 0.0]), np.array([c, 0.0, 0.0, s])]
    R = m.rotation_at(0.005)  # halfway: 0.005 rad about z
    assert R[1, 0] == pytest.approx(math.sin(0.005), rel=1e-6)
    m.velocity_mps = np.array([math.nan, 0.0, 0.0])
    assert not m.valid()


def test_readout_rotation_from_imu_interpolates_and_never_extrapolates():
    # A camera turning at 90 deg/s about its z axis, 200 Hz rows.
    w = math.radians(90.0)
    rows = []
    for k in range(-2, 12):
        a = w * k * 0.005
        rows.append(v.AttitudeSample(1_000_000_000 + k * 5_000_000, np.array([math.cos(a / 2), 0, 0, math.sin(a / 2)])))
    m = v.readout_rotation_from_imu(rows, 1_000_000_000, 0.032)
    assert m is not None and len(m.rotation) >= 8
    R = m.rotation_at(0.02)
    assert math.atan2(R[1, 0], R[0, 0]) == pytest.approx(w * 0.02, abs=1e-9)
    # The readout past the last row: no rotation model (None), not an extrapolation.
    assert v.readout_rotation_from_imu(rows, 1_000_000_000 + 40_000_000, 0.032) is None


def test_localizer_options_and_refine_pose_motion():
    o = v.LocalizerOptions(per_line_motion=False, track_max_gap_s=0.1)
    assert not o.per_line_motion and o.track_max_gap_s == pytest.approx(0.1)
    assert v.LocalizerOptions().per_line_motion
    assert v.LocalizerOptions().carry_yaw_offset
    assert v.LocalizerOptions(carry_yaw_offset=False).carry_yaw_offset is False
    assert v.LocalizerOptions().yaw_offset_drift_rad_per_sqrt_s == pytest.approx(math.radians(2.0))
    assert v.LocalizerTrack().yaw_offset is None
    assert v.ReplayOptions().warm_up_frames == 4
    assert v.ReplayOptions().block_frames == 60
    assert v.ReplayOptions(block_frames=0).block_frames == 0
    assert v.ReplayOptions(warm_up_frames=0).warm_up_frames == 0
    assert v.RefinementOptions().fit_velocity and not v.ReadoutMotion().fit_velocity
    cam = v.Camera(width=640, height=480, K=np.array([[500.0, 0, 319.5], [0, 500.0, 239.5], [0, 0, 1]]),
                   line_time_s=30e-6)
    assert v.readout_time_s(cam, np.array([10.0, 100.0])) == pytest.approx(100 * 30e-6)
    assert v.readout_duration_s(cam) == pytest.approx(479 * 30e-6)
    # Exact rim points of a camera looking up, still: refine_pose with a still motion
    # is the still refinement.
    pose = v.Pose(R=np.eye(3), t=np.array([0.0, 0.0, 0.0]))
    lamps = []
    for c in ([0.3, 0.2, 2.0], [-0.4, -0.1, 2.0]):
        pts = []
        for k in range(64):
            th = 2 * math.pi * k / 64
            X = np.array(c) + 0.1 * np.array([math.cos(th), math.sin(th), 0.0])
            Xc = pose.R.T @ (X - pose.t)
            pts.append(cam.K[:2, :2] @ (Xc[:2] / Xc[2]) + cam.K[:2, 2])
        lamps.append(v.LampObservation(lamp_position_m=np.array(c), lamp_radius_m=0.1, rim_points_px=pts))
    start = v.Pose(R=pose.R, t=np.array([0.005, -0.003, 0.002]))
    a = v.refine_pose(cam, lamps, start)
    b = v.refine_pose(cam, lamps, start, motion=v.ReadoutMotion())
    assert a.ok and b.ok
    assert np.array_equal(a.map_from_cam.t, b.map_from_cam.t)
    assert not b.velocity_fitted and np.array_equal(b.velocity_mps, np.zeros(3))
