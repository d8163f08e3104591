"""Decoder, renderer and Localizer on rendered frames; numpy image handling; the GIL."""

import threading
import time

import numpy as np
import pytest

import vlcloc
from conftest import q_enu_cam_of


def truth_by_id(frame):
    return {t.id: t for t in frame.lamps if t.visible}


def check_decode(result, frame):
    truths = truth_by_id(frame)
    assert sorted(result.matched_ids) == sorted(truths)
    for lamp in result.lamps:
        if lamp.reason == vlcloc.Reason.OK:
            t = truths[lamp.id]
            assert np.linalg.norm(lamp.ellipse.center_px - t.ellipse.center_px) < 1.0
            assert lamp.rim_points_px.shape[1] == 2 and len(lamp.rim_points_px) > 20
            assert lamp.conic_undistorted is not None


def test_render_frame(frame, scene):
    img = frame.image
    assert img.dtype == np.uint8 and img.shape == (scene.camera.height, scene.camera.width)
    assert img.base is not None  # a view of the frame's buffer, not a copy
    assert len(frame.lamps) == 2 and all(t.visible for t in frame.lamps)
    assert "RenderedFrame(" in repr(frame)
    with pytest.raises(ValueError):
        vlcloc.render_frame(scene.camera, scene.leds, vlcloc.Pose(), options=vlcloc.RenderOptions(bit_depth=12))


def test_decode_rendered_frame(decoder, frame):
    r = decoder.decode(frame.image)
    check_decode(r, frame)
    assert r.width == frame.image.shape[1] and "DecodeResult(" in repr(r)
    assert "DetectedLamp(id=" in repr(r.lamps[0])
    tracked = decoder.track(frame.image, r)
    assert sorted(tracked.matched_ids) == sorted(r.matched_ids)
    for lamp in r.lamps:
        if lamp.reason == vlcloc.Reason.OK:
            # The stripe fit's standard errors, the on-level the reflection test reads.
            assert 0 < lamp.frequency_sigma_hz < 0.04 * lamp.frequency_hz
            assert 0 < lamp.duty_sigma < 0.08 and -1 <= lamp.frequency_duty_correlation <= 1
            assert lamp.on_level > 0 and lamp.stripe_blur_lines >= 0 and lamp.exposure_lines > 0
    assert vlcloc.DecoderOptions().min_brightness_ratio == 0.5


def test_decode_uint16_and_bgr(scene, pose, decoder):
    f16 = vlcloc.render_frame(scene.camera, scene.leds, pose, options=vlcloc.RenderOptions(
        bit_depth=16, channels=3, ambient=scene.render.ambient, blur_sigma_px=0.5), seed=4)
    assert f16.image.dtype == np.uint16 and f16.image.shape[2] == 3
    check_decode(decoder.decode(f16.image), f16)


def test_decode_strided_and_non_contiguous(decoder, frame):
    img = frame.image
    ref = decoder.decode(img)
    h, w = img.shape
    # Row-strided view (a crop of a wider buffer): read in place.
    wide = np.zeros((h, w + 24), dtype=np.uint8)
    wide[:, 8:8 + w] = img
    view = wide[:, 8:8 + w]
    assert not view.flags.c_contiguous
    r1 = decoder.decode(view)
    # Pixels not packed within a row (a channel of a BGRA buffer, a Fortran array): copied once.
    bgra = np.zeros((h, w, 4), dtype=np.uint8)
    bgra[..., 1] = img
    r2 = decoder.decode(bgra[..., 1])
    r3 = decoder.decode(np.asfortranarray(img))
    for r in (r1, r2, r3):
        assert r.matched_ids == ref.matched_ids
        for a, b in zip(r.lamps, ref.lamps):
            np.testing.assert_allclose(a.ellipse.center_px, b.ellipse.center_px, atol=1e-9)


def test_decode_bad_images(decoder):
    with pytest.raises(TypeError, match="uint8 or uint16"):
        decoder.decode(np.zeros((10, 10), dtype=np.float32))
    with pytest.raises(ValueError, match="dimensions"):
        decoder.decode(np.zeros(10, dtype=np.uint8))
    with pytest.raises(ValueError, match="channels"):
        decoder.decode(np.zeros((10, 10, 2), dtype=np.uint8))
    # Degenerate but valid images come back cleanly as values.
    assert len(decoder.decode(np.zeros((0, 0), dtype=np.uint8)).lamps) == 0
    assert len(decoder.decode(np.full((480, 640), 255, dtype=np.uint8)).lamps) == 0
    assert len(decoder.decode(np.zeros((1, 1), dtype=np.uint8)).lamps) == 0


def test_decoder_rejects_invalid_camera(scene):
    with pytest.raises(ValueError, match="StripeDecoder: camera: image size must be positive"):
        vlcloc.StripeDecoder(vlcloc.Camera(), scene.leds)


def smoothed_square_wave(lines, first, period, exposure, duty, phase, off=12.0, on=180.0, noise=1.0, seed=0):
    """Mean level of each line: the PWM's on-fraction over the line's exposure [l, l + E] (in lines)."""
    def on_time(c):  # on-time of the square wave over [0, c] cycles
        return np.floor(c) * duty + np.minimum(c - np.floor(c), duty)
    c0 = (first + np.arange(lines)) / period + phase
    frac = (on_time(c0 + exposure / period) - on_time(c0)) / (exposure / period)
    return off + on * frac + noise * np.random.default_rng(seed).standard_normal(lines)


def test_stripe_hypothesis_on_a_smoothed_square_wave():
    P, duty, E, phase, first = 12.0, 0.4, 1.5, 0.3, 50.0
    y = smoothed_square_wave(42, first, P, E, duty, phase)
    c = first / P + phase
    assert abs((y[0] - 12.0) / 180.0 - vlcloc.pwm_on_fraction(c, E / P, duty)) < 0.05  # same model as the C++
    fit = vlcloc.fit_stripe_profile(y, first, E, off_level=12.0)
    assert fit.ok and abs(fit.period_lines - P) < 0.2 and abs(fit.duty - duty) < 0.03

    def test(code_duty):
        code = vlcloc.StripeCode(period_lines=P, period_tolerance_lines=0.04 * P, duty=code_duty, duty_tolerance=0.08)
        return vlcloc.test_stripe_hypothesis(y, first, E, clip_level=0.0, off_level=12.0, blur_sigma_lines=0.0,
                                             blur_prior_sigma_lines=0.0, fitted=fit, code=code)

    true, wrong = test(duty), test(duty + 0.3)
    assert true.ok and bool(true) and wrong.ok
    assert true.distance < 1.0, true
    assert wrong.distance > 2.0, wrong
    assert true.fit.ok and abs(true.fit.duty - duty) < 0.03
    assert true.free_fit is None or isinstance(true.free_fit, vlcloc.StripeFit)
    assert "StripeHypothesis(ok=True" in repr(true)
    # Invalid input is a value, not an exception.
    no_fit = vlcloc.fit_stripe_profile([1.0, 2.0, 3.0], 0.0, 1.0)
    assert not no_fit.ok and no_fit.reason == vlcloc.Reason.INVALID_INPUT and no_fit.why
    bad = vlcloc.test_stripe_hypothesis([1.0, 2.0, 3.0], 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, no_fit,
                                        vlcloc.StripeCode(period_lines=5.0, duty=0.5))
    assert not bad.ok and not bad and bad.reason == vlcloc.Reason.INVALID_INPUT and bad.why


def test_stripe_code_and_decoder_option():
    code = vlcloc.StripeCode(period_lines=8.0, duty=0.3)
    assert (code.period_lines, code.period_tolerance_lines, code.duty, code.duty_tolerance) == (8.0, 0.0, 0.3, 0.0)
    code.duty_tolerance = 0.08
    assert "StripeCode(period_lines=8" in repr(code) and "duty_tolerance=0.08" in repr(code)
    with pytest.raises(AttributeError):
        vlcloc.StripeCode(period=8.0)
    assert vlcloc.DecoderOptions().tone_curve == vlcloc.ToneCurve.AUTO
    assert vlcloc.DecoderOptions(tone_curve=vlcloc.ToneCurve.LINEAR).tone_curve == vlcloc.ToneCurve.LINEAR
    assert vlcloc.DecoderOptions().stripe_id_test is True
    opts = vlcloc.DecoderOptions(stripe_id_test=False)
    assert opts.stripe_id_test is False
    opts.stripe_id_test = True
    assert opts.stripe_id_test is True


def test_localizer_on_rendered_frame(scene, pose, frame):
    loc = vlcloc.Localizer(scene.camera, scene.leds, vlcloc.LocalizerOptions(solver=vlcloc.SolverChoice.EXACT))
    q = q_enu_cam_of(scene.leds, pose)
    r = loc.localize(frame.image, timestamp_ns=123, q_enu_cam=q)
    assert r.ok, r.why
    assert r.timestamp_ns == 123 and r.method == vlcloc.LocalizationMethod.TWO_LAMP_GRAVITY
    assert np.linalg.norm(r.position_m - pose.t) < 0.05
    assert sorted(r.lamp_ids) == ["L01", "L02"] and r.covariance.shape == (6, 6)
    assert r.quaternion.shape == (4,) and "LocalizationResult(Reason.OK" in repr(r)
    # Tracking state is the caller's.
    track = vlcloc.LocalizerTrack()
    r1 = loc.localize(frame.image, 0, q, track)
    assert r1.ok and track.previous is not None
    r2 = loc.localize(frame.image, 1, q, track=track)
    assert r2.ok
    track.reset()
    assert track.previous is None


def test_localizer_reasons_are_values(scene, pose, frame):
    loc = vlcloc.Localizer(scene.camera, scene.leds)
    black = np.zeros_like(frame.image)
    r = loc.localize(black, 0, q_enu_cam_of(scene.leds, pose))
    assert not r.ok and r.reason == vlcloc.Reason.NO_LAMP and r.why
    assert not bool(r)
    # Two lamps and no angle sensor: their conics alone give the pose.
    r = loc.localize(frame.image, 0, None)
    assert r.ok and r.method == vlcloc.LocalizationMethod.PNP_NO_ATTITUDE, r.why
    # One known lamp and no angle sensor: a reason, not an exception.
    one = vlcloc.LedMap(scene.leds.lamps[:1], map_north_rad=scene.leds.map_north_rad)
    r = vlcloc.Localizer(scene.camera, one).localize(frame.image, 0, None)
    assert not r.ok and r.reason in (vlcloc.Reason.NO_ATTITUDE, vlcloc.Reason.NOT_ENOUGH_LAMPS)
    assert isinstance(r.why, str) and r.why


def test_localizer_refined(scene, pose, frame):
    loc = vlcloc.Localizer(scene.camera, scene.leds)  # default: REFINED
    r = loc.localize(frame.image, 0, q_enu_cam_of(scene.leds, pose))
    assert r.ok, r.why
    assert np.linalg.norm(r.position_m - pose.t) < 0.05


def _big_frame(scene, pose):
    cam = vlcloc.Camera(width=3840, height=2160, K=scene.camera.K * np.array([[2, 1, 2], [1, 2, 2], [1, 1, 1]]),
                        line_time_s=scene.camera.line_time_s / 2)
    return cam, vlcloc.render_frame(cam, scene.leds, pose, options=scene.render, seed=5)


def test_gil_released_during_heavy_calls(scene, pose):
    """While a thread renders and decodes a 4K frame, the main thread keeps running Python: the
    longest pause it sees is much shorter than one render (it would be at least one render if the
    GIL were held)."""
    import sys

    cam, f = _big_frame(scene, pose)
    dec = vlcloc.StripeDecoder(cam, scene.leds)
    ref = dec.decode(f.image)
    t0 = time.perf_counter()
    vlcloc.render_frame(cam, scene.leds, pose, options=scene.render, seed=6)
    one = time.perf_counter() - t0
    results = []

    def work():
        for _ in range(2):
            fr = vlcloc.render_frame(cam, scene.leds, pose, options=scene.render, seed=6)
            results.append(dec.decode(fr.image))

    old = sys.getswitchinterval()
    sys.setswitchinterval(1e-4)
    try:
        worker = threading.Thread(target=work)
        last = time.perf_counter()
        longest = 0.0
        worker.start()
        while worker.is_alive():
            now = time.perf_counter()
            longest = max(longest, now - last)
            last = now
        worker.join()
    finally:
        sys.setswitchinterval(old)
    assert len(results) == 2 and all(r.matched_ids == ref.matched_ids for r in results)
    assert longest < 0.5 * one, (longest, one)


def test_concurrent_decodes_agree(decoder, frame):
    ref = decoder.decode(frame.image)
    out = [None] * 4

    def run(i):
        out[i] = decoder.decode(frame.image)

    threads = [threading.Thread(target=run, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=120)
    assert all(not t.is_alive() for t in threads)
    for r in out:
        assert r.matched_ids == ref.matched_ids


def test_real_optics_options_and_presets(scene, pose, tmp_path):
    names = vlcloc.simulation_preset_names()
    assert {"real-optics-bare-led", "real-optics-phone", "real-optics-module"} <= set(names)
    assert all(vlcloc.simulation_preset_description(n) for n in names)
    with pytest.raises(ValueError):
        vlcloc.simulation_preset_description("nope")
    phone = vlcloc.simulation_preset("real-optics-phone")
    assert phone.image_format == "jpeg" and phone.render.glare.enabled()
    assert (phone.camera.width, phone.camera.height) == (7712, 4352)
    # Off by default.
    o = scene.render
    base = vlcloc.render_frame(scene.camera, scene.leds, pose, options=o, seed=3)
    d = vlcloc.RenderOptions()
    assert d.radiance.is_uniform() and d.response.is_identity() and not d.glare.enabled()
    # A halo, a pattern, a tone curve and colour change the frame; the halo widens the lit lines.
    o2 = vlcloc.RenderOptions(bit_depth=8, channels=3, ambient=o.ambient, lamp_brightness=3.0,
                              glare=vlcloc.GlarePsf(halo_fraction=0.3, halo_width_px=20.0),
                              radiance=vlcloc.LampRadiance(centre_gain=1.0, unevenness=0.2),
                              response=vlcloc.CameraResponse(gamma=2.2, vignetting_loss=0.4,
                                                             lamp_colour_bgr=np.array([1.0, 0.95, 0.85])))
    fr = vlcloc.render_frame(scene.camera, scene.leds, pose, options=o2, seed=3)
    assert fr.image.shape == (scene.camera.height, scene.camera.width, 3)
    plain = vlcloc.render_frame(scene.camera, scene.leds, pose, options=vlcloc.RenderOptions(
        bit_depth=8, channels=3, ambient=o.ambient, lamp_brightness=3.0), seed=3)
    for a, b in zip(fr.lamps, plain.lamps):
        if a.visible and not a.on_border:
            assert a.lit_last_line - a.lit_first_line > b.lit_last_line - b.lit_first_line
    assert base.lamps[0].lit_first_line >= 0
    g = vlcloc.GlarePsf(halo_fraction=0.2, halo_width_px=5.0, halo_beta=2.0)
    R = vlcloc.glare_halo_radius_px(g)
    total = sum(vlcloc.glare_halo_profile(g, float(np.hypot(x, y)))
                for x in range(-R, R + 1) for y in range(-R, R + 1))
    assert abs(total - 1.0) < 1e-9
    assert abs(vlcloc.vignetting_factor(vlcloc.CameraResponse(vignetting_loss=0.4), 1.0) - 0.6) < 1e-12
    assert vlcloc.lamp_radiance(vlcloc.LampRadiance(), 0.5, 0.0) == 1.0
    p = str(tmp_path / "f.jpg")
    vlcloc.write_image(p, fr.image, 70)
    back = vlcloc.read_image(p)
    assert back.shape == fr.image.shape
    with pytest.raises(ValueError):
        vlcloc.render_frame(scene.camera, scene.leds, pose, options=vlcloc.RenderOptions(
            glare=vlcloc.GlarePsf(halo_fraction=1.0)))
