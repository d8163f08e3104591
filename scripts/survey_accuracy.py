#!/usr/bin/env python3
"""Accuracy of vlcloc_survey on simulated walks (the tables of docs/survey.md).

For each (preset, seed): the walk is simulated (vlcloc_simulate); a prior map is
made from the true leds.yaml with every lamp moved by up to 10 cm (uniform
direction, length uniform in [5, 10] cm) and its radius off by up to 15%; then
  - with ground truth: vlcloc_survey on the walk with the prior map;
  - without: groundtruth.csv removed, every lamp `surveyed: false` except two
    anchors (the two lamps seen fully in the most frames, at their true place);
  - each map (true, prior, surveyed with and without ground truth) replayed
    with vlcloc_replay on the same frames, position error against the truth.
Errors are against the simulator's true map; "seen fully in >= 3 frames" is from
its truth.csv (not from the decoder).

    python3 scripts/survey_accuracy.py [--build build/release] [--work build/survey_accuracy]
        [--walks grid-walk:1,grid-walk:2,hard:1] [--frames N] [--threads 2]
"""
import argparse
import csv
import json
import math
import os
import platform
import random
import re
import shutil
import statistics
import subprocess
import sys

# The angle sensor each preset simulates (docs/simulator.md), told to the survey and
# the replays as a user states their sensor's accuracy: (gravity, compass) 1 sigma, degrees.
SENSOR_SIGMA_DEG = {"hard": (0.5, 6.0)}


def sensor_args(preset):
    g, y = SENSOR_SIGMA_DEG.get(preset, (0.3, 3.0))
    return ["--gravity-sigma-deg", str(g), "--yaw-sigma-deg", str(y)]


LAMP_RE = re.compile(
    r'\{ id: "(?P<id>[^"]*)", position: \[ (?P<x>[^,]+), (?P<y>[^,]+), (?P<z>[^\]]+) \], radius: (?P<r>[^,]+), '
    r'frequency_hz: (?P<f>[^,]+), duty_cycle: (?P<d>[^,}]+?)(?:, surveyed: (?P<s>\w+))? \}')


def read_leds(path):
    north, lamps = 0.0, []
    for line in open(path):
        if line.startswith("map_north_deg:"):
            north = float(line.split(":")[1])
        m = LAMP_RE.search(line)
        if m:
            lamps.append(dict(id=m["id"], p=[float(m["x"]), float(m["y"]), float(m["z"])], r=float(m["r"]),
                              f=float(m["f"]), d=float(m["d"]), s=(m["s"] != "false")))
    return north, lamps


def write_leds(path, north, lamps):
    with open(path, "w") as f:
        f.write("%%YAML:1.0\n---\nmap_north_deg: %r\nleds:\n" % north)
        for l in lamps:
            f.write('  - { id: "%s", position: [ %r, %r, %r ], radius: %r, frequency_hz: %r, duty_cycle: %r%s }\n'
                    % (l["id"], l["p"][0], l["p"][1], l["p"][2], l["r"], l["f"], l["d"],
                       "" if l["s"] else ", surveyed: false"))


def perturb(lamps, rng):
    out = []
    for l in lamps:
        v = [rng.gauss(0, 1) for _ in range(3)]
        n = math.sqrt(sum(x * x for x in v))
        length = rng.uniform(0.05, 0.10)
        out.append(dict(l, p=[l["p"][k] + length * v[k] / n for k in range(3)], r=l["r"] * (1 + rng.uniform(-0.15, 0.15))))
    return out


def variant(src, dst, lamps, north, groundtruth=True):
    """A dataset folder sharing src's frames, with its own leds.yaml."""
    if os.path.exists(dst):
        shutil.rmtree(dst)
    os.makedirs(dst)
    for name in ["camera.yaml", "frames.csv", "imu.csv", "truth.csv"] + (["groundtruth.csv"] if groundtruth else []):
        if os.path.exists(os.path.join(src, name)):
            shutil.copy(os.path.join(src, name), dst)
    os.symlink(os.path.abspath(os.path.join(src, "frames")), os.path.join(dst, "frames"))
    write_leds(os.path.join(dst, "leds.yaml"), north, lamps)


def run(cmd):
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode not in (0, 3):
        sys.exit("failed (%d): %s\n%s%s" % (p.returncode, " ".join(cmd), p.stdout, p.stderr))
    return p.stdout


def errors(truth, surveyed, ids):
    t = {l["id"]: l for l in truth}
    s = {l["id"]: l for l in surveyed}
    pos = [math.dist(t[i]["p"], s[i]["p"]) for i in ids]
    rad = [abs(s[i]["r"] / t[i]["r"] - 1) for i in ids]
    return pos, rad


def paired_change_mm(csv_ref, csv_other):
    """Median over the frames both replays localized of (error with the other map - error
    with the reference map), mm: the change frame by frame, which the ratio of two medians
    of a spread-out error distribution does not show."""
    def errors_by_frame(path):
        with open(path) as f:
            return {r["index"]: float(r["position_error_m"]) for r in csv.DictReader(f)
                    if r["ok"] == "1" and r["position_error_m"]}
    ref, other = errors_by_frame(csv_ref), errors_by_frame(csv_other)
    return median_or_nan([1e3 * (other[k] - ref[k]) for k in ref if k in other])


def median_or_nan(v):
    return statistics.median(v) if v else float("nan")


def fmt_mm(v):
    return "—" if math.isnan(v) else "%.2f" % (1e3 * v)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default="build/release")
    ap.add_argument("--work", default="build/survey_accuracy")
    ap.add_argument("--walks", default="grid-walk:1,grid-walk:2,hard:1")
    ap.add_argument("--frames", type=int, default=0, help="frames per walk (default: the preset's)")
    ap.add_argument("--threads", type=int, default=2)
    a = ap.parse_args()
    bindir = os.path.join(a.build, "apps")
    sim, survey, replay = (os.path.join(bindir, n) for n in ("vlcloc_simulate", "vlcloc_survey", "vlcloc_replay"))
    os.makedirs(a.work, exist_ok=True)
    rows_gt, rows_nogt, rows_replay = [], [], []
    all_gt, all_nogt = [], []
    for walk in a.walks.split(","):
        preset, seed = walk.split(":")
        name = "%s_s%s" % (preset, seed)
        base = os.path.join(a.work, name)
        truth_dir = os.path.join(base, "truth")
        if not os.path.exists(os.path.join(truth_dir, "frames.csv")):
            cmd = [sim, "--preset", preset, "--seed", seed, "--out", truth_dir, "--quiet"]
            if a.frames:
                cmd += ["--frames", str(a.frames)]
            run(cmd)
        north, truth = read_leds(os.path.join(truth_dir, "leds.yaml"))
        full = {}
        with open(os.path.join(truth_dir, "truth.csv")) as f:
            for row in csv.DictReader(f):
                if row["on_border"] == "0":
                    full[row["lamp_id"]] = full.get(row["lamp_id"], 0) + 1
        nframes = sum(1 for _ in open(os.path.join(truth_dir, "frames.csv"))) - 1
        rng = random.Random(1000 * int(seed) + len(preset))
        prior = perturb(truth, rng)
        seen3 = [l["id"] for l in truth if full.get(l["id"], 0) >= 3]

        # With ground truth.
        gt_dir = os.path.join(base, "prior_gt")
        variant(truth_dir, gt_dir, prior, north)
        gt_map = os.path.join(base, "surveyed_gt.yaml")
        run([survey, gt_dir, "--out", gt_map, "--report", os.path.join(base, "survey_gt.json"),
             "--plot", os.path.join(base, "survey_gt.png"), "--threads", str(a.threads), "--quiet"] + sensor_args(preset))
        _, s_gt = read_leds(gt_map)
        rep = json.load(open(os.path.join(base, "survey_gt.json")))
        surveyed_ids = [l["id"] for l in rep["lamps"] if l["status"] == "surveyed"]
        ids = [i for i in seen3 if i in surveyed_ids]
        pos, rad = errors(truth, s_gt, ids)
        prior_pos, _ = errors(truth, prior, ids)
        all_gt += list(zip(pos, rad))
        sig = {l["id"]: l["position_sigma_m"] for l in rep["lamps"] if l["position_sigma_m"]}
        med_sig = statistics.median(math.sqrt(sum(x * x for x in sig[i])) for i in ids) if ids else float("nan")
        rows_gt.append((name, nframes, len(seen3), len(ids), median_or_nan(prior_pos), median_or_nan(pos),
                        max(pos, default=float("nan")), med_sig, max(rad, default=float("nan"))))

        # Without ground truth: two anchors.
        anchors = sorted(truth, key=lambda l: -full.get(l["id"], 0))[:2]
        anchor_ids = {l["id"] for l in anchors}
        prior_ng = [dict(t, s=True) if t["id"] in anchor_ids else dict(p, s=False) for t, p in zip(truth, prior)]
        ng_dir = os.path.join(base, "prior_nogt")
        variant(truth_dir, ng_dir, prior_ng, north, groundtruth=False)
        ng_map = os.path.join(base, "surveyed_nogt.yaml")
        run([survey, ng_dir, "--out", ng_map, "--report", os.path.join(base, "survey_nogt.json"),
             "--plot", os.path.join(base, "survey_nogt.png"), "--threads", str(a.threads), "--quiet"] + sensor_args(preset))
        _, s_ng = read_leds(ng_map)
        rep = json.load(open(os.path.join(base, "survey_nogt.json")))
        surveyed_ids = [l["id"] for l in rep["lamps"] if l["status"] == "surveyed"]
        ids_ng = [i for i in seen3 if i in surveyed_ids]
        pos, rad = errors(truth, s_ng, ids_ng)
        prior_pos, _ = errors(truth, prior, ids_ng)
        all_nogt += list(zip(pos, rad))
        unknown3 = [i for i in seen3 if i not in anchor_ids]
        pos_all, _ = errors(truth, s_ng, unknown3)  # the ones not surveyed count at their prior error
        rows_nogt.append((name, ",".join(sorted(anchor_ids)), len(unknown3), len(ids_ng),
                          median_or_nan(prior_pos), median_or_nan(pos), max(pos, default=float("nan")),
                          max(rad, default=float("nan")), median_or_nan(pos_all)))

        # Replays with each map, same frames, same ground truth.
        res = {}
        for label, lamps in (("true", truth), ("prior", prior), ("surveyed_gt", s_gt), ("surveyed_nogt", s_ng)):
            d = os.path.join(base, "replay_" + label)
            variant(truth_dir, d, [dict(l, s=True) for l in lamps], north)
            rj = os.path.join(base, "replay_%s.json" % label)
            rc = os.path.join(base, "replay_%s.csv" % label)
            run([replay, d, "--report", rj, "--csv", rc, "--threads", str(a.threads), "--quiet"] + sensor_args(preset))
            res[label] = json.load(open(rj))
        t = res["true"]["position_error_mm"]["median"]
        rows_replay.append((name, res["true"]["coverage"], t, res["prior"]["position_error_mm"]["median"],
                            res["surveyed_gt"]["position_error_mm"]["median"],
                            res["surveyed_nogt"]["position_error_mm"]["median"],
                            res["surveyed_gt"]["position_error_mm"]["median"] / t,
                            res["surveyed_nogt"]["position_error_mm"]["median"] / t,
                            res["surveyed_gt"]["coverage"], res["surveyed_nogt"]["coverage"],
                            *(paired_change_mm(os.path.join(base, "replay_true.csv"),
                                               os.path.join(base, "replay_%s.csv" % m))
                              for m in ("surveyed_gt", "surveyed_nogt"))))

    load = os.getloadavg()
    print("machine: %s, %d cores, load %.1f %.1f %.1f" % (platform.processor() or platform.machine(), os.cpu_count(), *load))
    print("\n### With ground-truth poses (lamps seen fully in >= 3 frames)\n")
    print("| walk | frames | lamps seen fully >= 3 | surveyed | prior median err mm | median err mm | max err mm | median 1σ mm | max radius err % |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows_gt:
        print("| %s | %d | %d | %d | %s | %s | %s | %s | %.2f |" % (r[0], r[1], r[2], r[3], fmt_mm(r[4]), fmt_mm(r[5]),
                                                               fmt_mm(r[6]), fmt_mm(r[7]), 100 * r[8]))
    if all_gt:
        p = [x[0] for x in all_gt]
        print("| all | | | %d | | %s | %s | | %.2f |" % (len(p), fmt_mm(statistics.median(p)), fmt_mm(max(p)),
                                                        100 * max(x[1] for x in all_gt)))
    print("\n### Without ground truth: two anchors + angle sensor (non-anchor lamps seen fully in >= 3 frames)\n")
    print("| walk | anchors | unknown lamps seen fully >= 3 | surveyed | prior median err mm | median err mm | max err mm | max radius err % | median err mm, all unknown seen >= 3 (not surveyed: prior) |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows_nogt:
        print("| %s | %s | %d | %d | %s | %s | %s | %.2f | %s |" % (r[0], r[1], r[2], r[3], fmt_mm(r[4]), fmt_mm(r[5]),
                                                                fmt_mm(r[6]), 100 * r[7], fmt_mm(r[8])))
    if all_nogt:
        p = [x[0] for x in all_nogt]
        print("| all | | | %d | | %s | %s | %.2f | |" % (len(p), fmt_mm(statistics.median(p)), fmt_mm(max(p)),
                                                        100 * max(x[1] for x in all_nogt)))
    print("\n### Replay (vlcloc_replay, refined) with each map: median position error, mm\n")
    print("| walk | coverage (true map) | true map | prior map | surveyed (gt) | surveyed (no gt) | ratio gt/true | ratio no-gt/true | coverage gt / no-gt | per-frame change gt / no-gt, median mm |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows_replay:
        print("| %s | %.3f | %.2f | %.2f | %.2f | %.2f | %.3f | %.3f | %.3f / %.3f | %+.2f / %+.2f |" % r)


if __name__ == "__main__":
    main()
