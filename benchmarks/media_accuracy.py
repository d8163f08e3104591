#!/usr/bin/env python3
"""Accuracy of the same simulated datasets stored as the media users record.

For each preset: vlcloc_simulate writes the PNG dataset; vlcloc_convert re-encodes
it as JPEG stills, as one lossless FFV1 .mkv and as one H.264 .mp4 (OpenCV's
writer, its own bit rate); with --crf, ffmpeg (Debian package `ffmpeg`) also
encodes H.264 .mp4s at those x264 CRFs, the quality knob phones and ffmpeg users
set. Every variant is replayed with vlcloc_replay, and a markdown table printed:
coverage, median/p90 position error, and the issue's bar (>= 99% localized,
median <= 1.3 x the PNG median + 0.5 mm).

usage: media_accuracy.py BIN_DIR WORK_DIR [--presets grid-walk,hard] [--frames N]
                         [--seed S] [--jpeg-quality Q] [--crf 18,23,28] [--threads N]
"""
import argparse
import json
import shutil
import subprocess
import sys
import time
from pathlib import Path


def run(cmd, **kw):
    r = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, **kw)
    if r.returncode != 0:
        sys.exit(f"failed ({r.returncode}): {' '.join(map(str, cmd))}\n{r.stderr}")
    return r


def frames_bytes(d: Path) -> int:
    return sum(p.stat().st_size for p in (d / "frames").iterdir())


def ffmpeg_mp4(png: Path, out: Path, crf: int, fps: float):
    """The PNG dataset's frames as one libx264 .mp4 at `crf` (yuv420p, preset medium)."""
    if out.exists():
        shutil.rmtree(out)
    shutil.copytree(png, out, ignore=shutil.ignore_patterns("*.png"))
    lines = (png / "frames.csv").read_text().splitlines()
    names = [l.split(",")[1] for l in lines[1:] if l.strip()]
    listing = out / "inputs.txt"
    listing.write_text("".join(f"file '{(png / 'frames' / n).resolve()}'\nduration {1 / fps}\n" for n in names))
    run(["ffmpeg", "-v", "error", "-y", "-f", "concat", "-safe", "0", "-i", listing, "-vsync", "passthrough",
         "-c:v", "libx264", "-preset", "medium", "-crf", crf, "-pix_fmt", "yuv420p", out / "frames" / "video.mp4"])
    listing.unlink()
    rows = [lines[0]] + [f"{l.split(',')[0]},video.mp4#{k}" for k, l in enumerate(lines[1:]) if l.strip()]
    (out / "frames.csv").write_text("\n".join(rows) + "\n")


def replay(bin_dir: Path, d: Path, threads: int) -> dict:
    report = d / "report.json"
    cmd = [bin_dir / "vlcloc_replay", d, "--report", report, "--quiet"]
    if threads:
        cmd += ["--threads", threads]
    run(cmd)
    return json.loads(report.read_text())


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("bin_dir", type=Path)
    ap.add_argument("work_dir", type=Path)
    ap.add_argument("--presets", default="grid-walk,hard")
    ap.add_argument("--frames", type=int, default=0, help="frames per preset (0: the preset's)")
    ap.add_argument("--seed", type=int, default=11)
    ap.add_argument("--jpeg-quality", type=int, default=90)
    ap.add_argument("--crf", default="", help="comma-separated x264 CRFs for ffmpeg-made .mp4s")
    ap.add_argument("--threads", type=int, default=0)
    a = ap.parse_args()
    crfs = [int(c) for c in a.crf.split(",") if c]
    if crfs and not shutil.which("ffmpeg"):
        sys.exit("--crf needs ffmpeg (apt-get install ffmpeg)")
    a.work_dir.mkdir(parents=True, exist_ok=True)
    rows = []
    for preset in a.presets.split(","):
        base = a.work_dir / preset
        png = base / "png"
        if png.exists():
            shutil.rmtree(png)
        cmd = [a.bin_dir / "vlcloc_simulate", "--preset", preset, "--out", png, "--seed", a.seed, "--quiet"]
        if a.frames:
            cmd += ["--frames", a.frames]
        t0 = time.time()
        run(cmd)
        print(f"{preset}: simulated in {time.time() - t0:.0f} s", file=sys.stderr, flush=True)
        variants = [("PNG (as simulated)", png)]
        for name, to, extra in [(f"JPEG q{a.jpeg_quality}", "jpeg", ["--jpeg-quality", a.jpeg_quality]),
                                ("FFV1 .mkv (lossless)", "mkv", []),
                                ("H.264 .mp4, OpenCV's writer", "mp4", [])]:
            d = base / to
            if d.exists():
                shutil.rmtree(d)
            run([a.bin_dir / "vlcloc_convert", png, "--out", d, "--to", to, "--quiet"] + extra)
            variants.append((name, d))
        for crf in crfs:
            d = base / f"mp4_crf{crf}"
            ffmpeg_mp4(png, d, crf, 30.0)
            variants.append((f"H.264 .mp4, x264 CRF {crf}", d))
        ref = None
        for name, d in variants:
            r = replay(a.bin_dir, d, a.threads)
            med = r["position_error_mm"]["median"]
            if ref is None:
                ref = med
            limit = 1.3 * ref + 0.5
            cov = r["coverage"]
            ok = cov >= 0.99 and med <= limit
            mbit = 8 * frames_bytes(d) / r["frames"] * 30 / 1e6
            rows.append(f"| {preset} | {name} | {frames_bytes(d) / r['frames'] / 1024:.0f} kB ({mbit:.1f} Mbit/s at 30 fps) | "
                        f"{r['localized']}/{r['frames']} ({100 * cov:.1f}%) | {med:.2f} | "
                        f"{r['position_error_mm']['p90']:.2f} | {limit:.2f} | {'yes' if ok else 'NO'} | "
                        f"{r['frames_per_s']:.1f} |")
            print(rows[-1], file=sys.stderr, flush=True)
    print("| preset | frames stored as | size per frame | localized | median error [mm] | p90 [mm] |"
          " bar: median <= [mm] | meets the bar | replay frames/s |")
    print("|---|---|---|---|---|---|---|---|---|")
    print("\n".join(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
