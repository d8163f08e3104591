#!/usr/bin/env python3
"""Accuracy of the closed-form solvers with realistic noise: the markdown tables of
docs/accuracy.md, section "Closed-form solvers".

Runs benchmarks/closed_form_accuracy (C++: scenes, noisy rim points, conic fits,
noisy attitude, the patent solver, the exact solvers), then PoseLib's upright
2-point solver (pip install poselib) on the same trials' lamp centres and gravity,
and prints median / p90 / max position error by camera height and by tilt.

    python3 scripts/accuracy_closed_form.py build/<dir>/benchmarks/closed_form_accuracy [trials] [seed]
    python3 scripts/accuracy_closed_form.py --csv trials.csv     # tables from a saved run
    python3 scripts/accuracy_closed_form.py BIN 400 7 --noise 0  # self-check on exact data
"""
import argparse
import csv
import io
import math
import pathlib
import platform
import re
import subprocess
import sys

import numpy as np
import poselib

# The CSV's reason columns hold Reason codes (the enum's order); their words are
# to_string's, both read from include/vlcloc/common.hpp so that they are listed once.
def _reason_words():
    text = (pathlib.Path(__file__).resolve().parents[1] / "include" / "vlcloc" / "common.hpp").read_text()
    enum = re.search(r"enum class Reason \{(.*?)\};", text, re.S).group(1)
    names = re.findall(r"^\s*(k\w+)", enum, re.M)
    words = dict(re.findall(r'case Reason::(k\w+): return "([^"]+)";', text))
    return [words[n] for n in names]


REASONS = _reason_words()

# PoseLib's upright solvers rotate about the camera's and world's y axis; ours
# about map z. P takes map z to y (a proper rotation: Rx(-90 deg)).
P_ZY = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])
# up2p returns NaN when the rotation it solves for is exactly the identity and
# the two points are at one height (its quadratic in the rotation parameter
# degenerates), and loses digits near it; that is the case here once the
# bearings are rotated by the sensor's attitude. Turning the world frame by a
# fixed yaw about y keeps the unknown rotation generic.
_A = 0.7
W_OFFSET = np.array([[math.cos(_A), 0.0, math.sin(_A)], [0.0, 1.0, 0.0], [-math.sin(_A), 0.0, math.cos(_A)]])


def yaw_of(R):
    return math.atan2(R[1, 0], R[0, 0])


def wrap_pi(a):
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def poselib_up2p(row):
    """Camera centre from PoseLib's up2p fed with the two poles and the noisy
    gravity: rotate the bearings by the sensor's attitude so that the remaining
    rotation is about gravity only, solve, keep the solution in front of the
    camera whose yaw is closest to the compass. None when no solution."""
    K = np.array([[row["fx"], 0.0, row["cx"]], [0.0, row["fy"], row["cy"]], [0.0, 0.0, 1.0]])
    R_att = np.array([[row["r%d%d" % (i, j)] for j in range(3)] for i in range(3)])  # R_map_cam (sensor)
    Kinv = np.linalg.inv(K)
    bearings, points = [], []
    for k in range(2):
        x = Kinv @ np.array([row["u%d" % k], row["v%d" % k], 1.0])
        x /= np.linalg.norm(x)
        # Virtual camera x' = R_v x, R_v = P R_att: its frame is the map frame
        # turned by the (unknown) yaw error and then by P.
        bearings.append(P_ZY @ R_att @ x)
        points.append(W_OFFSET @ P_ZY @ np.array([row["l%dx" % k], row["l%dy" % k], row["l%dz" % k]]))
    sols = poselib.up2p(np.array(bearings), np.array(points))
    best, best_dyaw = None, math.inf
    R_v = P_ZY @ R_att
    for pose in sols:
        Rp, tp = np.asarray(pose.R), np.asarray(pose.t)
        if not (np.all(np.isfinite(Rp)) and np.all(np.isfinite(tp))):
            continue
        if not all(np.dot(Rp @ X + tp, b) > 0.0 for X, b in zip(points, bearings)):
            continue  # cheirality
        R_map_cam = (W_OFFSET @ P_ZY).T @ Rp.T @ R_v
        dyaw = abs(wrap_pi(yaw_of(R_map_cam) - yaw_of(R_att)))
        if dyaw < best_dyaw:
            best_dyaw = dyaw
            best = (W_OFFSET @ P_ZY).T @ (-Rp.T @ tp)  # camera centre, map frame
    return best


def stats(errs):
    if not errs:
        return "n/a", "n/a", "n/a"
    a = np.array(errs) * 1000.0
    return "%.1f" % np.median(a), "%.1f" % np.percentile(a, 90), "%.1f" % a.max()


def table(rows, key, bins, solvers, title):
    out = ["**%s**" % title, ""]
    head = "| %s | trials |" % key[1] + "".join(" %s median / p90 / max (mm) | %s failed |" % (n, n) for n, _, _ in solvers)
    out.append(head)
    out.append("|" + "---|" * (2 + 2 * len(solvers)))
    for lo, hi in bins:
        sel = [r for r in rows if lo <= r[key[0]] < hi]
        cells = ["%g-%g" % (lo, round(hi, 2)), str(len(sel))]
        for _, ok_key, err_key in solvers:
            errs = [r[err_key] for r in sel if r[ok_key] == 0]
            med, p90, mx = stats(errs)
            cells.append("%s / %s / %s" % (med, p90, mx))
            cells.append("%d" % (len(sel) - len(errs)))
        out.append("| " + " | ".join(cells) + " |")
    out.append("")
    return "\n".join(out)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("binary", nargs="?")
    ap.add_argument("trials", nargs="?", type=int, default=20000)
    ap.add_argument("seed", nargs="?", type=int, default=1)
    ap.add_argument("--noise", type=float, default=1.0)
    ap.add_argument("--csv")
    args = ap.parse_args()
    if args.csv:
        text = open(args.csv).read()
    elif args.binary:
        text = subprocess.run([args.binary, str(args.trials), str(args.seed), str(args.noise)], check=True,
                              capture_output=True, text=True).stdout
    else:
        ap.error("give the closed_form_accuracy binary or --csv")
    rows = []
    for r in csv.DictReader(io.StringIO(text)):
        rows.append({k: float(v) for k, v in r.items()})
    two = [r for r in rows if r["scenario"] == 0]
    four = [r for r in rows if r["scenario"] == 1]
    for r in two:
        c = poselib_up2p(r)
        r["up2p_reason"] = 0 if c is not None else 2
        r["up2p_err_m"] = float(np.linalg.norm(c - np.array([r["tx"], r["ty"], r["tz"]]))) if c is not None else 0.0

    solvers2 = [("patent", "patent_reason", "patent_err_m"), ("exact", "exact_reason", "exact_err_m"),
                ("PoseLib up2p", "up2p_reason", "up2p_err_m"), ("1 lamp + compass", "one_reason", "one_err_m")]
    height_bins = [(1.0, 1.5), (1.5, 2.0), (2.0, 2.5), (2.5, 3.0001)]
    tilt_bins = [(0.0, 15.0), (15.0, 30.0), (30.0, 45.0001)]
    print("<!-- generated by scripts/accuracy_closed_form.py (%d two-lamp trials, seed %d, noise scale %g; "
          "poselib %s, %s) -->" % (len(two), args.seed, args.noise, getattr(poselib, "__version__", "?"),
                                  platform.platform()))
    print()
    print(table(two, ("depth_m", "camera below lamps (m)"), height_bins, solvers2,
                "Two lamps: position error by camera height"))
    print(table(two, ("tilt_deg", "tilt (deg)"), tilt_bins, solvers2, "Two lamps: position error by tilt"))
    print(table(two, ("tilt_deg", "tilt (deg)"), [(0.0, 45.0001)], solvers2, "Two lamps: all trials"))
    yaw = [r["exact_yaw_err_deg"] for r in two if r["exact_reason"] == 0]
    if yaw:
        print("Exact solver yaw error (deg): median %.3f, p90 %.3f, max %.3f (compass noise: 3 deg)."
              % (np.median(yaw), np.percentile(yaw, 90), max(yaw)))
        print()
    fails = {}
    for name, ok_key, _ in solvers2:
        reasons = {}
        for r in two:
            if r[ok_key] != 0:
                reasons[REASONS[int(r[ok_key])]] = reasons.get(REASONS[int(r[ok_key])], 0) + 1
        fails[name] = reasons
    print("Failures by reason: " + "; ".join(
        "%s: %s" % (n, ", ".join("%s %d" % kv for kv in sorted(f.items())) or "none") for n, f in fails.items()) + ".")
    print()
    if four:
        solvers4 = [("N-lamp exact + gravity", "multi_reason", "multi_err_m"),
                    ("PnP, no attitude", "pnp_reason", "pnp_err_m")]
        print(table(four, ("depth_m", "camera below lamps (m)"), height_bins, solvers4,
                    "Four lamps (%d trials): position error by camera height" % len(four)))
        print(table(four, ("tilt_deg", "tilt (deg)"), tilt_bins, solvers4,
                    "Four lamps: position error by tilt"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
