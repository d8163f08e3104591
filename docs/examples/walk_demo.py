#!/usr/bin/env python3
"""Simulate a walk under a grid of PWM ceiling lamps, decode and localize every frame, and plot the
estimated trajectory against the truth.

Each frame: the simulator renders what the phone's rolling-shutter camera sees at the true pose; the
angle sensor's attitude is the true one plus noise (0.3 deg gravity, 3 deg compass); the Localizer
decodes the stripes, identifies the lamps and solves the pose (tracking lamps between frames).

    python docs/examples/walk_demo.py --frames 90 --out walk_demo.png
"""

import argparse
import time

import numpy as np

import vlcloc


def noisy_attitude(R_enu_cam, rng, gravity_sigma_rad, yaw_sigma_rad):
    """R_measured = Rz(e_yaw) Rx(e_x) Ry(e_y) R_enu_cam, the simulator's sensor model (white part only)."""
    e = rng.normal(0.0, [gravity_sigma_rad, gravity_sigma_rad, yaw_sigma_rad])
    R = vlcloc.rot_z(e[2]) @ vlcloc.rot_x(e[0]) @ vlcloc.rot_y(e[1]) @ R_enu_cam
    return vlcloc.Pose(R=R).quaternion()  # [w, x, y, z]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=90, help="frames to simulate (30 fps)")
    ap.add_argument("--solver", default="refined", choices=["patent", "exact", "refined"])
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--out", default="walk_demo.png", help="PNG to write")
    args = ap.parse_args()

    scene = vlcloc.simulation_preset("grid-walk")
    cam, leds = scene.camera, scene.leds
    options = vlcloc.LocalizerOptions(solver=vlcloc.parse_solver_choice(args.solver))
    localizer = vlcloc.Localizer(cam, leds, options)
    track = vlcloc.LocalizerTrack()
    rng = np.random.default_rng(args.seed)
    R_enu_map = vlcloc.enu_from_map(leds.map_north_rad)

    truth, est, ok, reasons, times = [], [], [], [], []
    t_start = time.perf_counter()
    for i in range(args.frames):
        t = i / scene.frame_rate_hz
        pose = vlcloc.trajectory_pose(scene.trajectory, scene.frame_rate_hz, t)
        frame = vlcloc.render_frame(cam, leds, pose, frame_time_s=scene.start_time_s + t, options=scene.render,
                                    seed=args.seed * 100003 + i)
        q = noisy_attitude(R_enu_map @ pose.R, rng, np.deg2rad(0.3), np.deg2rad(3.0))
        r = localizer.localize(frame.image, timestamp_ns=int(round((scene.start_time_s + t) * 1e9)), q_enu_cam=q,
                               track=track)
        truth.append(pose.t)
        est.append(r.position_m if r.ok else np.zeros(3))
        ok.append(r.ok)
        reasons.append(r.reason)
        times.append(t)
    wall = time.perf_counter() - t_start

    truth, est, ok, times = np.array(truth), np.array(est), np.array(ok), np.array(times)
    err = np.linalg.norm(est - truth, axis=1)
    print(f"{args.frames} frames in {wall:.1f} s ({args.frames / wall:.1f} frames/s incl. rendering), "
          f"solver {args.solver}")
    print(f"localized {ok.sum()}/{len(ok)}; position error median {np.median(err[ok]) * 100:.1f} cm, "
          f"p90 {np.percentile(err[ok], 90) * 100:.1f} cm, max {err[ok].max() * 100:.1f} cm")
    for reason in sorted({x for x in reasons if x != vlcloc.Reason.OK}, key=int):
        print(f"  {sum(1 for x in reasons if x == reason)} frames: {reason.text}")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(13, 5.5), gridspec_kw={"width_ratios": [1.3, 1]})
    lamps = np.array([l.position_m for l in leds.lamps])
    ax.scatter(lamps[:, 0], lamps[:, 1], marker="*", s=160, c="gold", edgecolors="k", label="lamps", zorder=3)
    for l in leds.lamps:
        ax.annotate(l.id, l.position_m[:2], textcoords="offset points", xytext=(6, 6), fontsize=8)
    ax.plot(truth[:, 0], truth[:, 1], "k-", lw=2, label="truth")
    ax.plot(est[ok, 0], est[ok, 1], "o", ms=3.5, c="tab:red", label=f"vlcloc ({args.solver})")
    ax.plot(truth[~ok, 0], truth[~ok, 1], "x", c="tab:gray", label="not localized")
    ax.set_aspect("equal")
    ax.set_xlabel("map x [m]")
    ax.set_ylabel("map y [m]")
    ax.set_title("Trajectory from above")
    ax.legend(loc="best", fontsize=8)
    ax.grid(alpha=0.3)
    ax2.plot(times[ok], err[ok] * 100, ".-", c="tab:red")
    ax2.set_xlabel("time [s]")
    ax2.set_ylabel("position error [cm]")
    ax2.set_title(f"Error: median {np.median(err[ok]) * 100:.1f} cm, {ok.sum()}/{len(ok)} frames")
    ax2.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
