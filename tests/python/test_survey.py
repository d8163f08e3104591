"""The map survey and the code-plan check from Python (vlcloc.survey, vlcloc.check_codes)."""

import json

import numpy as np
import pytest

import vlcloc


@pytest.fixture(scope="module")
def walk(tmp_path_factory):
    d = tmp_path_factory.mktemp("survey_walk")
    vlcloc.simulate_dataset(vlcloc.simulation_preset("two-lamps-static"), str(d), seed=4)
    return d


def moved(leds, offsets, scale=1.0):
    lamps = leds.lamps
    for lamp, off in zip(lamps, offsets):
        lamp.position_m = lamp.position_m + np.asarray(off)
        lamp.radius_m = lamp.radius_m * scale
    return vlcloc.LedMap(lamps, leds.map_north_rad)


def test_surveyed_key_round_trips(tmp_path):
    lamp = vlcloc.Lamp("A", [0, 0, 3], 0.05, 1000.0, 0.5, surveyed=False)
    assert not lamp.surveyed
    path = str(tmp_path / "leds.yaml")
    vlcloc.save_led_map(vlcloc.LedMap([lamp, vlcloc.Lamp("B", [1, 0, 3], 0.05, 1500.0, 0.5)]), path)
    back = vlcloc.load_led_map(path)
    assert [l.surveyed for l in back.lamps] == [False, True]


@pytest.mark.skipif(not vlcloc.survey_available(), reason="built without Ceres")
def test_survey_with_groundtruth_returns_map_and_report(walk):
    ds = vlcloc.read_dataset(str(walk))
    truth = vlcloc.read_dataset(str(walk)).leds  # kept apart: moved() edits the lamps it is given
    ds.leds = moved(ds.leds, [[0.06, -0.03, 0.04], [-0.05, 0.07, -0.02]], scale=1.1)
    r = vlcloc.survey(ds, vlcloc.SurveyOptions(threads=2))
    assert r.ok, r.why
    assert r.used_groundtruth
    for lamp, t in zip(r.map.lamps, truth.lamps):
        assert np.linalg.norm(lamp.position_m - t.position_m) < 0.01
        assert abs(lamp.radius_m / t.radius_m - 1) < 0.02
    ls = r.lamps[0]
    assert ls.status == vlcloc.LampSurveyStatus.SURVEYED
    assert len(ls.frames) >= 3 and ls.has_covariance
    assert ls.position_sigma_m.shape == (3,)
    assert 0.04 < ls.shift_m < 0.12
    assert ls.code.detections > 0
    report = json.loads(r.report_json(ds))
    assert report["lamps"][0]["id"] == ls.id
    assert report["lamps"][0]["code"]["map_frequency_hz"] == truth.lamps[0].frequency_hz


def test_survey_without_groundtruth_needs_two_anchors(walk):
    ds = vlcloc.read_dataset(str(walk))
    lamps = ds.leds.lamps
    lamps[1].surveyed = False
    ds.leds = vlcloc.LedMap(lamps, ds.leds.map_north_rad)
    with pytest.raises(vlcloc.DatasetError) as info:
        vlcloc.survey(ds, vlcloc.SurveyOptions(ignore_groundtruth=True))
    assert info.value.field == "leds[].surveyed"
    assert "at least 2 anchors" in str(info.value)


def test_check_codes_flags_a_close_pair():
    # The camera and the close pair of tests/test_survey.cpp, where renders decoded
    # independently confirm the confusion (2% apart in frequency, same duty).
    cam = vlcloc.Camera()
    cam.width, cam.height = 640, 480
    cam.K = np.array([[900.0, 0.0, 319.5], [0.0, 900.0, 239.5], [0.0, 0.0, 1.0]])
    cam.line_time_s = 1.0 / (30.0 * 500.0)
    cam.exposure_s = 60e-6
    leds = vlcloc.LedMap([vlcloc.Lamp("A", [0, 0, 3], 0.06, 1800.0, 0.5),
                          vlcloc.Lamp("B", [1, 0, 3], 0.06, 1836.0, 0.5),
                          vlcloc.Lamp("C", [2, 0, 3], 0.06, 3600.0, 0.3)])
    r = vlcloc.check_codes(cam, leds, vlcloc.CodeCheckOptions(min_radius_px=24.0, renders_per_lamp=4))
    assert r.confused_pairs == 1
    ab = r.pairs[0]
    assert (ab.a, ab.b) == (0, 1) and ab.confused and ab.rendered
    assert ab.suggested_frequency_hz > 0
    far = [p for p in r.pairs if p.b == 2]
    assert all(not p.rendered and not p.confused for p in far)
    assert vlcloc.code_distance(leds.lamps[0], leds.lamps[1]) == pytest.approx(ab.distance)
    assert [lamp.why for lamp in r.lamps] == ["", "", ""]  # every code readable at 24 px
    # 200 Hz: a 75-line period, 0.64 periods across a 24 px lamp.
    slow = vlcloc.check_codes(cam, vlcloc.LedMap([vlcloc.Lamp("S", [0, 0, 3], 0.06, 200.0, 0.5)]),
                              vlcloc.CodeCheckOptions(min_radius_px=24.0))
    assert "min_periods" in slow.lamps[0].why
