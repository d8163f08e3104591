#!/usr/bin/env python3
"""Accuracy of vlcloc_replay on cameras that move during the readout (the simulator's
motion presets and walk-turn at other turn rates), the time model (--per-line-motion, the
default) beside --frame-as-one-pose on the same renders; prints the markdown tables of
docs/accuracy.md ("Moving cameras"): by preset and seed, and by the frame's rotation rate
(all seeds' walk-turn renders).

    python3 scripts/replay_motion.py [--build build/release] [--work build/motion] [--threads 2]
                                     [--seeds 1,2,3]

Renders go to WORK/sSEED/NAME (made once, reused).

The rotation rate of a frame is the angle between the true attitudes of it and the
next frame (groundtruth.csv) over their time difference.
"""
import argparse
import csv
import math
import os
import platform
import statistics
import subprocess
import sys

PRESETS = ["walk-turn", "hand-shake", "robot-vibration"]
# walk-turn with other turn rates (deg/s of the turning's peak; the walk's own sway
# and the path's corners add to it), as scene files.
TURN_RATES = [0, 60, 200]
BINS = [(0, 30), (30, 60), (60, 100), (100, 150), (150, 1e9)]
SCENE = """preset: walk-turn
name: walk-turn-{rate}
trajectory:
  type: walk
  waypoints: [[-1.8, -0.6, 1.0], [0.6, -0.6, 1.2], [1.8, -1.2, 2.0], [1.2, 0.6, 0.3], [-1.2, 0.6, 0.8]]
  speed_mps: 1.0
  max_tilt_deg: 25
  turn_rate_deg_s: {rate}
  turn_period_s: 2.5
  motion_during_readout: true
"""


def quat_angle(a, b):
    d = abs(sum(x * y for x, y in zip(a, b)))
    return 2.0 * math.acos(min(1.0, d))


def rotation_rates(data):
    """deg/s per frame index, from consecutive groundtruth rows."""
    rows = []
    with open(os.path.join(data, "groundtruth.csv")) as f:
        for r in csv.DictReader(f):
            rows.append((int(r["timestamp_ns"]), [float(r[k]) for k in ("qw", "qx", "qy", "qz")]))
    rates = {}
    for i in range(len(rows)):
        j = i + 1 if i + 1 < len(rows) else i - 1
        dt = abs(rows[j][0] - rows[i][0]) * 1e-9
        rates[i] = math.degrees(quat_angle(rows[i][1], rows[j][1]) / dt)
    return rates


def errors(table):
    out = {}
    with open(table) as f:
        for r in csv.DictReader(f):
            if r["ok"] == "1" and r["position_error_m"]:
                out[int(r["index"])] = 1e3 * float(r["position_error_m"])
    return out


def stats(v):
    if not v:
        return float("nan"), float("nan")
    v = sorted(v)
    return statistics.median(v), v[min(len(v) - 1, int(round(0.9 * (len(v) - 1))))]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default="build/release")
    ap.add_argument("--work", default="build/motion")
    ap.add_argument("--threads", default="2")
    ap.add_argument("--seeds", default="1", help="simulator seeds, comma separated")
    args = ap.parse_args()
    apps = os.path.join(args.build, "apps")
    os.makedirs(args.work, exist_ok=True)
    specs = [(p, ["--preset", p]) for p in PRESETS]
    for rate in TURN_RATES:
        scene = os.path.join(args.work, f"turn{rate}.yaml")
        with open(scene, "w") as f:
            f.write(SCENE.format(rate=rate))
        specs.append((f"walk-turn-{rate}", [scene]))
    seeds = args.seeds.split(",")
    sets = [(name, spec, seed) for seed in seeds for name, spec in specs]
    per_set, by_bin = [], {b: {"line": [], "one": [], "frames": 0} for b in BINS}
    for name, spec, seed in sets:
        data = os.path.join(args.work, f"s{seed}", name)
        if not os.path.exists(os.path.join(data, "frames.csv")):
            subprocess.run([os.path.join(apps, "vlcloc_simulate"), *spec, "--out", data, "--seed", seed,
                            "--quiet"], check=True, stderr=subprocess.DEVNULL)
        res = {}
        for mode, extra in (("line", ["--per-line-motion"]), ("one", ["--frame-as-one-pose"])):
            table = os.path.join(args.work, f"s{seed}", f"{name}-{mode}.csv")
            subprocess.run([os.path.join(apps, "vlcloc_replay"), data, "--quiet", "--threads", args.threads,
                            "--csv", table, *extra], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            res[mode] = errors(table)
        rates = rotation_rates(data)
        n = len(rates)
        per_set.append((f"{name}, seed {seed}", n, statistics.median(rates.values()), res))
        if name.startswith("walk-turn"):
            for i, rate in rates.items():
                for b in BINS:
                    if b[0] <= rate < b[1]:
                        by_bin[b]["frames"] += 1
                        for mode in ("line", "one"):
                            if i in res[mode]:
                                by_bin[b][mode].append(res[mode][i])
    print(f"Machine: {platform.machine()}, {os.cpu_count()} cores, {platform.platform()}; "
          f"replay with {args.threads} threads; simulator seeds {args.seeds}.\n")
    print("| renders | frames | rotation rate median °/s | time model: localized | median mm | p90 mm "
          "| frame as one pose: localized | median mm | p90 mm |")
    print("|---|---|---|---|---|---|---|---|---|")
    for name, n, rate, res in per_set:
        ml, pl = stats(list(res["line"].values()))
        mo, po = stats(list(res["one"].values()))
        print(f"| {name} | {n} | {rate:.0f} | {100 * len(res['line']) / n:.1f}% | {ml:.1f} | {pl:.1f} "
              f"| {100 * len(res['one']) / n:.1f}% | {mo:.1f} | {po:.1f} |")
    print("\nwalk-turn renders (all turn rates and seeds) by the frame's rotation rate:\n")
    print("| rotation rate °/s | frames | time model: localized | median mm | p90 mm "
          "| frame as one pose: localized | median mm | p90 mm |")
    print("|---|---|---|---|---|---|---|---|")
    for b in BINS:
        d = by_bin[b]
        if not d["frames"]:
            continue
        ml, pl = stats(d["line"])
        mo, po = stats(d["one"])
        label = f"{b[0]}-{b[1]}" if b[1] < 1e8 else f">= {b[0]}"
        print(f"| {label} | {d['frames']} | {100 * len(d['line']) / d['frames']:.1f}% | {ml:.1f} | {pl:.1f} "
              f"| {100 * len(d['one']) / d['frames']:.1f}% | {mo:.1f} | {po:.1f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
