#!/usr/bin/env python3
"""Plot of the refinement's accuracy (CSV written by accuracy_refinement).

Usage: plot_refinement_accuracy.py refinement_accuracy.csv docs/figures/refinement_accuracy.png
Needs matplotlib (Debian: python3-matplotlib).
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main() -> int:
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    with open(sys.argv[1], newline="") as f:
        rows = list(csv.DictReader(f))
    tilts = sorted({(float(r["tilt_lo_deg"]), float(r["tilt_hi_deg"])) for r in rows})
    fig, axes = plt.subplots(1, len(tilts), figsize=(3.2 * len(tilts), 3.4), sharey=True)
    for ax, (lo, hi) in zip(axes, tilts):
        sel = sorted((r for r in rows if float(r["tilt_lo_deg"]) == lo), key=lambda r: float(r["depth_lo_m"]))
        h = [0.5 * (float(r["depth_lo_m"]) + float(r["depth_hi_m"])) for r in sel]
        ax.plot(h, [1e3 * float(r["rmse_exact_m"]) for r in sel], "s-", label="exact closed form")
        ax.plot(h, [1e3 * float(r["rmse_refined_m"]) for r in sel], "o-", label="refined (dense LM)")
        ax.plot(h, [1e3 * float(r["crlb_m"]) for r in sel], "k--", label="Cramer-Rao bound")
        ax.set_title(f"tilt {lo:.0f}-{hi:.0f} deg")
        ax.set_xlabel("height below lamps (m)")
        ax.grid(True, alpha=0.3)
    axes[0].set_ylabel("position RMSE (mm)")
    axes[0].legend(fontsize=8)
    fig.suptitle("2 lamps, 200 rim points each, 0.3 px noise, gravity 0.3 deg", fontsize=10)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main())
