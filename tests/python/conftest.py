"""Shared fixtures: a small two-lamp scene (the simulator's preset) and frames rendered from it."""

import numpy as np
import pytest

import vlcloc


def q_enu_cam_of(leds, pose):
    """The angle sensor's attitude R_enu_cam = R_enu_map R_map_cam as [w, x, y, z]."""
    R_enu_cam = vlcloc.enu_from_map(leds.map_north_rad) @ pose.R
    return vlcloc.Pose(R=R_enu_cam).quaternion()


@pytest.fixture(scope="session")
def scene():
    return vlcloc.simulation_preset("two-lamps-static")


@pytest.fixture(scope="session")
def pose(scene):
    return scene.trajectory.poses[1]  # 1.4 m below the lamps, tilted 8 deg


@pytest.fixture(scope="session")
def frame(scene, pose):
    return vlcloc.render_frame(scene.camera, scene.leds, pose, frame_time_s=0.0, options=scene.render, seed=3)


@pytest.fixture(scope="session")
def decoder(scene):
    return vlcloc.StripeDecoder(scene.camera, scene.leds)


def rotation_from_euler(yaw, pitch, roll):
    """R = Rz(yaw) Ry(pitch) Rx(roll), built with numpy only."""
    cz, sz = np.cos(yaw), np.sin(yaw)
    cy, sy = np.cos(pitch), np.sin(pitch)
    cx, sx = np.cos(roll), np.sin(roll)
    Rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    Ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    Rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    return Rz @ Ry @ Rx


def upward_pose(t, yaw, tilt_x, tilt_y):
    """A camera looking up: R_map_cam = I has the optical axis along map +z (x along X, y along Y);
    turned by yaw about z and tilted about the camera's x and y."""
    return vlcloc.Pose(R=rotation_from_euler(yaw, tilt_y, tilt_x), t=np.asarray(t, dtype=float))
