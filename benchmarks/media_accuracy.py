#!/usr/bin/env python3
"""Accuracy of the same simulated datasets stored as the media users record.

For each preset and seed: vlcloc_simulate writes the PNG dataset; vlcloc_convert
re-encodes it as JPEG stills, as one lossless FFV1 .mkv and as one H.264 .mp4 at
each x264 CRF of --crf (vlcloc's writer: libx264, preset medium, yuv420p; the
default CRF is vlcloc's). With --ffmpeg-crf, the ffmpeg tool (Debian package
`ffmpeg`) also encodes .mp4s from the PNGs at those CRFs, as a user's own encoding
would. Every variant is replayed with vlcloc_replay, and a markdown table printed:
size, coverage, median/p90 position error, the issue's bar (>= 99% localized,
median <= 1.3 x the PNG median + 0.5 mm), and the frames' paired change against the
PNG dataset (the median of a wide error distribution moves more than its frames).

usage: media_accuracy.py BIN_DIR WORK_DIR [--presets grid-walk,hard] [--seeds 11]
                         [--frames N] [--jpeg-quality Q] [--crf 12,23] [--ffmpeg-crf 23]
                         [--threads N]
"""
import argparse
import csv
import json
import shutil
import statistics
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
    """The PNG dataset's frames as one libx264 .mp4 made by the ffmpeg tool at `crf`."""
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


def replay(bin_dir: Path, d: Path, threads: int):
    """The replay's report and its per-frame position errors (mm; None where not localized)."""
    report, table = d / "report.json", d / "replay.csv"
    cmd = [bin_dir / "vlcloc_replay", d, "--report", report, "--csv", table, "--quiet"]
    if threads:
        cmd += ["--threads", threads]
    run(cmd)
    with open(table) as f:
        errors = [1e3 * float(r["position_error_m"]) if r["ok"] == "1" and r["position_error_m"] else None
                  for r in csv.DictReader(f)]
    return json.loads(report.read_text()), errors


def paired(ref, errs):
    """Median of the per-frame change against the reference and median of its size (mm)."""
    d = [e - r for r, e in zip(ref, errs) if r is not None and e is not None]
    if not d:
        return float("nan"), float("nan")
    return statistics.median(d), statistics.median(abs(x) for x in d)


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("bin_dir", type=Path)
    ap.add_argument("work_dir", type=Path)
    ap.add_argument("--presets", default="grid-walk,hard")
    ap.add_argument("--seeds", default="11", help="comma-separated simulator seeds")
    ap.add_argument("--frames", type=int, default=0, help="frames per preset (0: the preset's)")
    ap.add_argument("--jpeg-quality", type=int, default=90)
    ap.add_argument("--crf", default="12,23", help="comma-separated x264 CRFs for vlcloc_convert's .mp4s")
    ap.add_argument("--ffmpeg-crf", default="", help="comma-separated x264 CRFs for the ffmpeg tool's .mp4s")
    ap.add_argument("--threads", type=int, default=0)
    a = ap.parse_args()
    crfs = [int(c) for c in a.crf.split(",") if c]
    ffmpeg_crfs = [int(c) for c in a.ffmpeg_crf.split(",") if c]
    if ffmpeg_crfs and not shutil.which("ffmpeg"):
        sys.exit("--ffmpeg-crf needs ffmpeg (apt-get install ffmpeg)")
    a.work_dir.mkdir(parents=True, exist_ok=True)
    rows = []
    for preset in a.presets.split(","):
        for seed in [int(s) for s in a.seeds.split(",") if s]:
            base = a.work_dir / f"{preset}-s{seed}"
            png = base / "png"
            if png.exists():
                shutil.rmtree(png)
            cmd = [a.bin_dir / "vlcloc_simulate", "--preset", preset, "--out", png, "--seed", seed, "--quiet"]
            if a.frames:
                cmd += ["--frames", a.frames]
            t0 = time.time()
            run(cmd)
            print(f"{preset} seed {seed}: simulated in {time.time() - t0:.0f} s", file=sys.stderr, flush=True)
            variants = [("PNG (as simulated)", png, None)]
            encodings = [(f"JPEG q{a.jpeg_quality}", "jpeg", ["--jpeg-quality", a.jpeg_quality], "jpeg"),
                         ("FFV1 .mkv (lossless)", "mkv", [], "mkv")]
            encodings += [(f"H.264 .mp4, CRF {c}", "mp4", ["--crf", c], f"mp4_crf{c}") for c in crfs]
            for name, to, extra, sub in encodings:
                d = base / sub
                if d.exists():
                    shutil.rmtree(d)
                t0 = time.time()
                run([a.bin_dir / "vlcloc_convert", png, "--out", d, "--to", to, "--quiet"] + extra)
                variants.append((name, d, time.time() - t0))
            for c in ffmpeg_crfs:
                d = base / f"ffmpeg_crf{c}"
                ffmpeg_mp4(png, d, c, 30.0)
                variants.append((f"H.264 .mp4, ffmpeg tool CRF {c}", d, None))
            ref = ref_errors = None
            for name, d, _ in variants:
                r, errs = replay(a.bin_dir, d, a.threads)
                med = r["position_error_mm"]["median"]
                if ref is None:
                    ref, ref_errors = med, errs
                limit = 1.3 * ref + 0.5
                cov = r["coverage"]
                ok = cov >= 0.99 and med <= limit
                change, size = paired(ref_errors, errs)
                mbit = 8 * frames_bytes(d) / r["frames"] * 30 / 1e6
                rows.append(f"| {preset} | {seed} | {name} | {frames_bytes(d) / r['frames'] / 1024:.0f} kB "
                            f"({mbit:.1f} Mbit/s at 30 fps) | {r['localized']}/{r['frames']} ({100 * cov:.1f}%) | "
                            f"{med:.2f} | {r['position_error_mm']['p90']:.2f} | {limit:.2f} | "
                            f"{'yes' if ok else 'NO'} | {change:+.2f} | {size:.2f} |")
                print(rows[-1], file=sys.stderr, flush=True)
    print("| preset | seed | frames stored as | size per frame | localized | median error [mm] | p90 [mm] |"
          " bar: median <= [mm] | meets the bar | per frame against PNG: median change [mm] | median size of the"
          " change [mm] |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    print("\n".join(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
