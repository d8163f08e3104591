#!/usr/bin/env python3
"""End-to-end accuracy of vlcloc_replay on the simulator's presets, every solver
measured in one run on the same frames; prints the markdown table of
docs/accuracy.md ("End to end").

    python3 scripts/replay_accuracy.py [--build build/release] [--work build/accuracy] [--threads 2]
"""
import argparse
import csv
import json
import statistics
import os
import platform
import subprocess
import sys

PRESETS = ["two-lamps-static", "grid-walk", "hard", "one-lamp", "no-imu"]
SOLVERS = ["patent", "exact", "refined"]
# The angle sensor each preset simulates (docs/simulator.md), told to the replay as
# a user states their sensor's accuracy: (gravity, compass) 1 sigma in degrees.
SENSOR_SIGMA_DEG = {"hard": (0.5, 6.0)}


def two_lamp_frames(data, table):
    """Coverage and errors over the frames with >= 2 lamps in view according to
    the simulator's truth.csv (not the decoder's count)."""
    in_view = {}
    with open(os.path.join(data, "truth.csv")) as f:
        for row in csv.DictReader(f):
            in_view[int(row["frame"])] = in_view.get(int(row["frame"]), 0) + 1
    frames = {i for i, n in in_view.items() if n >= 2}
    ok, err = 0, []
    with open(table) as f:
        for row in csv.DictReader(f):
            if int(row["index"]) in frames and row["ok"] == "1":
                ok += 1
                if row["position_error_m"]:
                    err.append(1e3 * float(row["position_error_m"]))
    err.sort()
    q = lambda p: err[min(len(err) - 1, int(round(p * (len(err) - 1))))] if err else float("nan")
    return {"frames": len(frames), "localized": ok, "median": statistics.median(err) if err else float("nan"),
            "p90": q(0.9)}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default="build/release")
    ap.add_argument("--work", default="build/accuracy")
    ap.add_argument("--threads", default="2")
    ap.add_argument("--seed", default="1")
    args = ap.parse_args()
    apps = os.path.join(args.build, "apps")
    os.makedirs(args.work, exist_ok=True)
    rows = []
    for preset in PRESETS:
        data = os.path.join(args.work, preset)
        if not os.path.exists(os.path.join(data, "frames.csv")):
            subprocess.run([os.path.join(apps, "vlcloc_simulate"), "--preset", preset, "--out", data,
                            "--seed", args.seed], check=True, stderr=subprocess.DEVNULL)
        for solver in SOLVERS:
            report = os.path.join(args.work, f"{preset}-{solver}.json")
            table = os.path.join(args.work, f"{preset}-{solver}.csv")
            plot = os.path.join(args.work, f"{preset}-{solver}.png")
            subprocess.run([os.path.join(apps, "vlcloc_replay"), data, "--solver", solver, "--quiet",
                            "--threads", args.threads, "--report", report, "--plot", plot, "--csv", table,
                            "--gravity-sigma-deg", str(SENSOR_SIGMA_DEG.get(preset, (0.3, 3.0))[0]),
                            "--yaw-sigma-deg", str(SENSOR_SIGMA_DEG.get(preset, (0.3, 3.0))[1])],
                           check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            with open(report) as f:
                r = json.load(f)
            r["truth2"] = two_lamp_frames(data, table)
            rows.append((preset, solver, r))
    print(f"Machine: {platform.machine()}, {os.cpu_count()} cores, {platform.platform()}; "
          f"replay with {args.threads} threads; simulator seed {args.seed}.\n")
    print("| preset | solver | frames | localized | ≥2 lamps in view: localized | ≥2 lamps: median mm | ≥2 lamps: p90 mm "
          "| all: median mm | all: p90 mm | all: max mm | yaw median ° | yaw p90 ° | frames/s | time reading PNG |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for preset, solver, r in rows:
        p, y, t = r["position_error_mm"], r["yaw_error_deg"], r["time_s"]
        busy = t["read_images"] + t["decode"] + t["solve"]
        t2 = r["truth2"]
        cov2 = f"{100 * t2['localized'] / t2['frames']:.1f}% of {t2['frames']}" if t2["frames"] else "no such frame"
        print(f"| {preset} | {solver} | {r['frames']} | {100 * r['coverage']:.1f}% | {cov2} | "
              f"{t2['median']:.1f} | {t2['p90']:.1f} | "
              f"{p['median']:.1f} | {p['p90']:.1f} | {p['max']:.1f} | {y['median']:.2f} | {y['p90']:.2f} | "
              f"{r['frames_per_s']:.1f} | {100 * t['read_images'] / busy if busy else 0:.0f}% |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
