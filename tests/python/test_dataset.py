"""Dataset I/O, DatasetError mapping, simulate + replay with numpy outputs, the stubs."""

import ast
import os
import pathlib

import numpy as np
import pytest

import vlcloc


LEDS_BROKEN = """map_north_deg: 0
leds:
  - id: A
    position: [0, 0, 3]
    radius: 0.07
    frequency_hz: 1800
    duty_cycle: 0.4
  - id: B
    position: [1, 0, 3]
    radius: -0.5
    frequency_hz: 2600
    duty_cycle: 0.6
"""


def test_dataset_error_carries_file_line_field(tmp_path):
    path = tmp_path / "leds.yaml"
    path.write_text(LEDS_BROKEN)  # the second lamp's radius (line 10) is negative
    with pytest.raises(vlcloc.DatasetError) as info:
        vlcloc.load_led_map(str(path))
    e = info.value
    assert isinstance(e, ValueError)
    assert e.file == str(path)
    assert e.line == 10
    assert e.field == "leds[1].radius"
    assert str(e) == f"{e.file}:{e.line}: {e.field}: {e.message}"
    assert e.message == "must be > 0, found -0.5"


def test_dataset_error_for_missing_file(tmp_path):
    with pytest.raises(vlcloc.DatasetError) as info:
        vlcloc.read_dataset(str(tmp_path / "nope"))
    assert info.value.line == 0 and info.value.field == "dataset" and "does not exist" in str(info.value)
    with pytest.raises(ValueError):  # DatasetError is a ValueError
        vlcloc.load_camera(str(tmp_path / "camera.yaml"))


def test_camera_and_map_files_round_trip(tmp_path, scene):
    vlcloc.save_camera(scene.camera, str(tmp_path / "camera.yaml"))
    cf = vlcloc.load_camera_file(str(tmp_path / "camera.yaml"))
    assert cf.format == vlcloc.CalibrationFormat.OPENCV
    np.testing.assert_array_equal(cf.camera.K, scene.camera.K)
    assert cf.camera.line_time_s == scene.camera.line_time_s
    vlcloc.save_led_map(scene.leds, str(tmp_path / "leds.yaml"))
    m = vlcloc.load_led_map(str(tmp_path / "leds.yaml"))
    assert [l.id for l in m.lamps] == [l.id for l in scene.leds.lamps]
    assert m.map_north_rad == scene.leds.map_north_rad


def test_image_io_round_trip(tmp_path, frame):
    p = str(tmp_path / "f.png")
    vlcloc.write_png(p, frame.image)
    back = vlcloc.read_image(p)
    assert back.dtype == np.uint8 and back.shape == frame.image.shape
    np.testing.assert_array_equal(back, frame.image)
    with pytest.raises(vlcloc.DatasetError):
        vlcloc.read_image(str(tmp_path / "missing.png"))


@pytest.fixture(scope="module")
def simulated(tmp_path_factory):
    out = tmp_path_factory.mktemp("sim") / "two-lamps"
    scene = vlcloc.simulation_preset("two-lamps-static")
    calls = []
    summary = vlcloc.simulate_dataset(scene, str(out), seed=1, frames_override=4,
                                      progress=lambda done, total: calls.append((done, total)))
    assert summary.frames == 4 and calls[-1] == (4, 4)
    return out


def test_read_dataset(simulated):
    ds = vlcloc.read_dataset(str(simulated))
    assert len(ds.frames) == 4 and ds.has_imu and ds.has_groundtruth
    assert ds.frame_timestamps_ns.dtype == np.int64 and ds.frame_timestamps_ns.shape == (4,)
    assert ds.groundtruth_positions.shape[1] == 3 and ds.groundtruth_quaternions.shape[1] == 4
    q = vlcloc.interpolate_attitude(ds.imu, int(ds.frames[0].timestamp_ns))
    assert q.shape == (4,) and abs(np.linalg.norm(q) - 1) < 1e-9
    assert vlcloc.groundtruth_at(ds, int(ds.frames[0].timestamp_ns)) is not None
    with pytest.raises(IndexError):
        ds.frame_path(99)


def test_replay_returns_numpy_columns(simulated):
    opts = vlcloc.ReplayOptions(threads=2, localizer=vlcloc.LocalizerOptions(solver=vlcloc.SolverChoice.EXACT))
    r = vlcloc.replay_dataset(str(simulated), opts)
    n = len(r)
    assert n == 4 and r.timestamps_ns.shape == (n,) and r.positions_m.shape == (n, 3)
    assert r.quaternions.shape == (n, 4) and r.ok.dtype == bool and r.ok.all()
    assert r.has_error.all() and np.all(r.position_errors_m < 0.1)
    assert all(x == vlcloc.Reason.OK for x in r.reasons)
    s = r.summary.to_dict()
    assert s["frames"] == 4 and s["localized"] == 4 and s["position_error_m"]["count"] == 4
    assert s["solver"] == "exact"
    assert "frames" in str(r.summary)
    assert r.frames[0].result.ok and r.frames[0].position_error_m is not None
    ds = vlcloc.read_dataset(str(simulated))
    r2 = vlcloc.replay_dataset(ds, opts)  # a Dataset works as well as a path
    np.testing.assert_allclose(r2.positions_m, r.positions_m, atol=1e-9)


def test_stubs_ship_and_cover_the_module():
    pkg = pathlib.Path(vlcloc.__file__).parent
    assert (pkg / "py.typed").exists()
    stub = pkg / "_core.pyi"
    assert stub.exists()
    tree = ast.parse(stub.read_text())
    names = {n.name for n in tree.body if isinstance(n, (ast.ClassDef, ast.FunctionDef))}
    names |= {t.id for n in tree.body if isinstance(n, (ast.Assign, ast.AnnAssign))
              for t in (n.targets if isinstance(n, ast.Assign) else [n.target]) if isinstance(t, ast.Name)}
    public = {n for n in dir(vlcloc._core) if not n.startswith("_")}
    missing = public - names
    assert not missing, missing
