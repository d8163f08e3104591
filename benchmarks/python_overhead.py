#!/usr/bin/env python3
"""Cost of calling vlcloc from Python versus the same call in C++, measured side by side.

1. solve_two_lamp_exact on an exact two-lamp scene: Python calls (batches of N in a Python loop)
   vs a C++ loop over the same inputs (vlcloc._core._timing, steady_clock, a compiler barrier per
   call so nothing is hoisted). Reported: medians of the per-call time over the batches, and the
   difference (the binding's overhead: argument conversion, result object, the loop itself).
2. StripeDecoder.decode on a rendered 1080p numpy frame: the Python call vs the C++ call on the
   same buffer. Reported: medians and the ratio.

Batches alternate between Python and C++ so that load on the machine hits both alike.
The C++ loops live in vlcloc._core._timing, which only a benchmark build has:
    pip install . -C cmake.define.VLCLOC_PYTHON_TIMING=ON
(or CMake with -DVLCLOC_BUILD_PYTHON=ON -DVLCLOC_PYTHON_TIMING=ON).
Usage: python benchmarks/python_overhead.py [--rounds 31] [--calls 2000] [--decodes 21]
"""

import argparse
import platform
import statistics
import time

import numpy as np

import vlcloc
from vlcloc import _core

if not hasattr(_core, "_timing"):
    raise SystemExit("vlcloc._core._timing is missing: build with VLCLOC_PYTHON_TIMING=ON (see this file's docstring)")


def exact_scene():
    K = np.array([[1400.0, 0.0, 960.0], [0.0, 1400.0, 540.0], [0.0, 0.0, 1.0]])
    yaw, tx = 0.7, 0.08
    Rz = np.array([[np.cos(yaw), -np.sin(yaw), 0], [np.sin(yaw), np.cos(yaw), 0], [0, 0, 1]])
    Rx = np.array([[1, 0, 0], [0, np.cos(tx), -np.sin(tx)], [0, np.sin(tx), np.cos(tx)]])
    pose = vlcloc.Pose(R=Rz @ Rx, t=[0.5, 0.2, 1.4])
    obs = [vlcloc.LampObservation(vlcloc.disk_image_conic(K, pose, c, 0.075), c, 0.075)
           for c in (np.array([0.0, 0.0, 3.0]), np.array([1.2, 0.1, 3.0]))]
    att = vlcloc.AttitudeMeasurement(R_map_cam=pose.R)
    return K, obs[0], obs[1], att, pose


def bench_exact(rounds, calls):
    K, a, b, att, pose = exact_scene()
    opt = vlcloc.ExactOptions()
    s = vlcloc.solve_two_lamp_exact(K, [a, b], att, opt)
    assert s.ok and np.linalg.norm(s.map_from_cam.t - pose.t) < 1e-6
    f = vlcloc.solve_two_lamp_exact
    ab = [a, b]
    py_ns, cpp_ns = [], []
    for _ in range(rounds):
        t0 = time.perf_counter_ns()
        for _ in range(calls):
            f(K, ab, att, opt)
        py_ns.append((time.perf_counter_ns() - t0) / calls)
        cpp_ns.extend(_core._timing.two_lamp_exact_ns(K, a, b, att, opt, 1, calls))
    # The same with the options left to their default (one argument fewer to convert).
    py_default = []
    for _ in range(rounds):
        t0 = time.perf_counter_ns()
        for _ in range(calls):
            f(K, ab, att)
        py_default.append((time.perf_counter_ns() - t0) / calls)
    return statistics.median(py_ns), statistics.median(cpp_ns), statistics.median(py_default)


def bench_decode(decodes):
    scene = vlcloc.simulation_preset("two-lamps-static")
    cam = scene.camera
    frame = vlcloc.render_frame(cam, scene.leds, scene.trajectory.poses[1], options=scene.render, seed=1)
    img = frame.image
    dec = vlcloc.StripeDecoder(cam, scene.leds)
    r = dec.decode(img)
    assert len(r.matched_ids) == 2, r
    py_ms, cpp_ms = [], []
    for _ in range(decodes):
        t0 = time.perf_counter()
        dec.decode(img)
        py_ms.append((time.perf_counter() - t0) * 1e3)
        cpp_ms.extend(_core._timing.decode_ms(dec, img, 1))
    return img.shape, statistics.median(py_ms), statistics.median(cpp_ms)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=31)
    ap.add_argument("--calls", type=int, default=2000)
    ap.add_argument("--decodes", type=int, default=21)
    args = ap.parse_args()
    print(f"machine: {platform.machine()}, {platform.platform()}, Python {platform.python_version()}, "
          f"vlcloc {vlcloc.__version__}, numpy {np.__version__}")
    py, cpp, py_default = bench_exact(args.rounds, args.calls)
    print(f"\nsolve_two_led_exact ({args.rounds} alternating batches of {args.calls} calls, medians per call)")
    print("| call | time per call | minus C++ |")
    print("|---|---:|---:|")
    print(f"| C++ loop | {cpp / 1e3:.3f} us | |")
    print(f"| Python, options given | {py / 1e3:.3f} us | {(py - cpp) / 1e3:+.3f} us |")
    print(f"| Python, options default | {py_default / 1e3:.3f} us | {(py_default - cpp) / 1e3:+.3f} us |")
    shape, dpy, dcpp = bench_decode(args.decodes)
    print(f"\nStripeDecoder.decode on a rendered {shape[1]}x{shape[0]} uint8 frame "
          f"({args.decodes} alternating calls, medians)")
    print("| call | time | ratio to C++ |")
    print("|---|---:|---:|")
    print(f"| C++ | {dcpp:.2f} ms | 1.000 |")
    print(f"| Python (numpy, no copy) | {dpy:.2f} ms | {dpy / dcpp:.3f} |")


if __name__ == "__main__":
    main()
