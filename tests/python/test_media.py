"""Media: stills of every kind, video files (NAME#INDEX rows), re-encoding a dataset, replay of a video."""

import numpy as np
import pytest

import vlcloc


def test_video_frame_names():
    assert vlcloc.parse_video_frame_name("walk.mp4#12") == ("walk.mp4", 12)
    assert vlcloc.parse_video_frame_name("000001.png") is None
    assert vlcloc.parse_video_frame_name("a#b.png") is None
    assert vlcloc.video_frame_name("walk.mp4", 3) == "walk.mp4#3"


def test_still_kinds_round_trip(tmp_path):
    rng = np.random.default_rng(1)
    grey = rng.integers(0, 256, (24, 40), dtype=np.uint8)
    colour = rng.integers(0, 256, (24, 40, 3), dtype=np.uint8)
    deep = rng.integers(0, 65536, (24, 40), dtype=np.uint16)
    for name, img in [("g.png", grey), ("c.png", colour), ("d.png", deep), ("g.tif", grey), ("d.tiff", deep)]:
        vlcloc.write_image(str(tmp_path / name), img)
        np.testing.assert_array_equal(vlcloc.read_image(str(tmp_path / name)), img)  # lossless
    vlcloc.write_image(str(tmp_path / "c.jpg"), colour, jpeg_quality=100)
    back = vlcloc.read_image(str(tmp_path / "c.jpg"))
    assert back.shape == colour.shape and back.dtype == np.uint8
    g = vlcloc.read_image(str(tmp_path / "c.png"), grey=True)
    assert g.shape == (24, 40)
    with pytest.raises(vlcloc.DatasetError):
        vlcloc.write_image(str(tmp_path / "d.jpg"), deep)  # JPEG holds 8 bits
    with pytest.raises(vlcloc.DatasetError):
        vlcloc.write_image(str(tmp_path / "x.bmpx"), grey)


def test_video_writer_reader_lossless(tmp_path):
    path = str(tmp_path / "v.mkv")
    frames = [np.full((48, 64), 10 * k, dtype=np.uint8) for k in range(4)]
    with vlcloc.VideoWriter(path, vlcloc.VideoCodec.FFV1, 64, 48, colour=False) as w:
        for f in frames:
            w.write(f)
        assert w.frames_written == 4
    r = vlcloc.VideoReader(path, grey=True)
    assert r.skip_to(1)
    np.testing.assert_array_equal(r.read(), frames[1])
    assert r.next_index == 2
    assert not r.skip_to(0)
    np.testing.assert_array_equal(r.read(), frames[2])
    assert r.read() is not None and r.read() is None
    with pytest.raises(vlcloc.DatasetError):
        vlcloc.VideoReader(str(tmp_path / "missing.mp4"))


def test_convert_and_replay_a_video_dataset(tmp_path):
    png = tmp_path / "png"
    vlcloc.simulate_dataset(vlcloc.simulation_preset("two-lamps-static"), str(png), seed=2, frames_override=3)
    mkv = tmp_path / "mkv"
    vlcloc.convert_dataset(str(png), str(mkv), vlcloc.FrameEncoding(kind=vlcloc.FrameEncoding.Kind.VIDEO))
    ds = vlcloc.read_dataset(str(mkv))
    assert [f.filename for f in ds.frames] == ["video.mkv#0", "video.mkv#1", "video.mkv#2"]
    assert ds.frames[0].line == 2
    opts = vlcloc.ReplayOptions(threads=2, localizer=vlcloc.LocalizerOptions(solver=vlcloc.SolverChoice.EXACT))
    ref = vlcloc.replay_dataset(vlcloc.read_dataset(str(png)), opts)
    r = vlcloc.replay_dataset(ds, opts)
    assert r.summary.localized == ref.summary.localized == 3
    for a, b in zip(r.frames, ref.frames):
        np.testing.assert_allclose(a.result.map_from_cam.t, b.result.map_from_cam.t, atol=1e-9)


def test_h264_crf(tmp_path):
    assert vlcloc.video_codec_available(vlcloc.VideoCodec.H264)
    frames = [np.tile(np.arange(64, dtype=np.uint8) * 3 + k, (48, 1)) for k in range(4)]
    sizes = {}
    for crf in (vlcloc.DEFAULT_H264_CRF, 40):
        path = tmp_path / f"c{crf}.mp4"
        with vlcloc.VideoWriter(str(path), vlcloc.VideoCodec.H264, 64, 48, colour=False, h264_crf=crf) as w:
            for f in frames:
                w.write(f)
        sizes[crf] = path.stat().st_size
        r = vlcloc.VideoReader(str(path), grey=True)
        assert np.abs(r.read().astype(int) - frames[0]).mean() < (3 if crf < 20 else 20)
    assert sizes[vlcloc.DEFAULT_H264_CRF] > sizes[40]
    with pytest.raises(vlcloc.DatasetError):
        vlcloc.VideoWriter(str(tmp_path / "bad.mp4"), vlcloc.VideoCodec.H264, 64, 48, colour=False, h264_crf=60)
    enc = vlcloc.FrameEncoding(kind=vlcloc.FrameEncoding.Kind.VIDEO, codec=vlcloc.VideoCodec.H264, h264_crf=18)
    assert enc.h264_crf == 18
