#!/usr/bin/env python3
"""Draws docs/figures/time_model.png: a rolling-shutter frame's lines and two lamps on
a time axis, with the angle sensor's rows and the pose model of docs/localizer.md.
The numbers are the phone camera of the simulator's presets (1080 lines, line time
1/(30 x 1125) s, 60 us exposure) and a 200 Hz angle sensor.

    python3 scripts/plot_time_model.py [--out docs/figures/time_model.png]

Needs matplotlib.
"""
import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

LINES = 1080
LINE_TIME_MS = 1e3 / (30.0 * 1125.0)
EXPOSURE_MS = 0.06
IMU_PERIOD_MS = 5.0
# Two lamps: the lines their images cover.
LAMPS = [("lamp A", 150, 330, "tab:orange"), ("lamp B", 640, 760, "tab:green")]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="docs/figures/time_model.png")
    args = ap.parse_args()
    readout_ms = (LINES - 1) * LINE_TIME_MS
    fig, ax = plt.subplots(figsize=(10, 4.6), dpi=110)
    # Lines: each one's exposure window [k * line_time, k * line_time + exposure], every 20th drawn.
    for k in range(0, LINES, 20):
        t = k * LINE_TIME_MS
        ax.plot([t, t + EXPOSURE_MS * 20], [k, k], color="0.75", lw=0.8)
    ax.plot([0, readout_ms], [0, LINES - 1], color="0.35", lw=1.0, ls="--")
    ax.text(readout_ms * 0.72, LINES * 0.50, "line k starts its exposure at\ntimestamp + k x line_time",
            color="0.3", fontsize=9, rotation=0)
    # Lamps: their lines, and the times of those lines.
    for name, l0, l1, color in LAMPS:
        t0, t1 = l0 * LINE_TIME_MS, l1 * LINE_TIME_MS
        ax.axhspan(l0, l1, xmin=0.0, xmax=1.0, color=color, alpha=0.10)
        ax.add_patch(plt.Rectangle((t0, l0), t1 - t0, l1 - l0, color=color, alpha=0.45))
        tm = 0.5 * (t0 + t1)
        ax.plot([tm, tm], [-120, l0], color=color, lw=1.2, ls=":")
        ax.text(t1 + 0.4, 0.5 * (l0 + l1), f"{name}: lines {l0}-{l1}\nrim points at {t0:.1f}-{t1:.1f} ms,\n"
                f"each with the pose at its line", color=color, fontsize=9, va="center")
    # The angle sensor's rows and the frame timestamp.
    k = -1
    while k * IMU_PERIOD_MS <= readout_ms + IMU_PERIOD_MS:
        ax.plot(k * IMU_PERIOD_MS, -120, marker="v", color="tab:blue", ms=7)
        k += 1
    ax.text(-1.0, -185, "imu.csv rows (200 Hz): attitude slerped to each point's time, never extrapolated",
            color="tab:blue", fontsize=9)
    ax.axvline(0.0, color="k", lw=1.5)
    ax.text(0.2, LINES + 40, "frame timestamp = start of exposure of line 0:\nthe reported pose, "
            "R(0), t(0)", fontsize=9)
    ax.text(readout_ms - 0.2, LINES + 40, f"last line {readout_ms:.1f} ms", fontsize=9, ha="right")
    ax.text(-2.0, -275, "pose at tau:  R(tau) = R(0) R_rel(tau)  (the sensor's relative rotation);   "
            "t(tau) = t(0) + v tau  (v from the track)", fontsize=9)
    ax.set_xlim(-2.5, readout_ms + 10.0)
    ax.set_ylim(-340, LINES + 130)
    ax.invert_yaxis()
    ax.set_xlabel("time after the frame timestamp tau (ms)")
    ax.set_ylabel("image line (row)")
    ax.set_title("The time model: each lamp is seen from the pose at its own lines' time")
    fig.tight_layout()
    fig.savefig(args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
