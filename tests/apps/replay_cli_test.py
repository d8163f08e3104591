#!/usr/bin/env python3
"""vlcloc_replay on broken datasets (issue: bad datasets never crash the tool).

    replay_cli_test.py APPS_DIR WORK_DIR

Simulates a small dataset with vlcloc_simulate, then breaks a copy of it in one
way per case and runs vlcloc_replay on it:
- a broken configuration or index must stop with exit status 1 and one message
  that names the file, the line and the field;
- a bad frame must be skipped with a warning, the rest replayed, exit status 0.
"""
import os
import re
import shutil
import subprocess
import sys


def run(cmd):
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    return p.returncode, p.stdout, p.stderr


def edit(path, fn):
    with open(path) as f:
        text = f.read()
    with open(path, "w") as f:
        f.write(fn(text))


def replace_line(path, lineno, new):
    """1-based line number."""
    def fn(text):
        lines = text.split("\n")
        lines[lineno - 1] = new
        return "\n".join(lines)
    edit(path, fn)


def main():
    apps, work = sys.argv[1], sys.argv[2]
    simulate = os.path.join(apps, "vlcloc_simulate")
    replay = os.path.join(apps, "vlcloc_replay")
    shutil.rmtree(work, ignore_errors=True)
    good = os.path.join(work, "good")
    rc, _, err = run([simulate, "--preset", "two-lamps-static", "--out", good, "--seed", "3"])
    assert rc == 0, err
    frames = sorted(os.listdir(os.path.join(good, "frames")))
    with open(os.path.join(good, "leds.yaml")) as f:
        leds_lines = f.read().split("\n")
    lamp_line = next(i for i, l in enumerate(leds_lines, 1) if '"L02"' in l)
    with open(os.path.join(good, "camera.yaml")) as f:
        cam_lines = f.read().split("\n")
    k_line = next(i for i, l in enumerate(cam_lines, 1) if l.strip().startswith("data: [ 1400"))
    k_key_line = next(i for i, l in enumerate(cam_lines, 1) if l.startswith("camera_matrix:"))

    failures = []

    def case(name, breaker, expect_rc, must_contain=(), line=None, warn=None):
        d = os.path.join(work, name)
        shutil.copytree(good, d)
        breaker(d)
        rc, out, err = run([replay, d, "--quiet", "--threads", "2", "--out", os.path.join(d, "traj.tum")])
        problems = []
        if rc != expect_rc:
            problems.append(f"exit status {rc}, expected {expect_rc}")
        if rc < 0:
            problems.append(f"killed by signal {-rc}")
        for s in must_contain:
            if s not in err:
                problems.append(f"stderr lacks {s!r}")
        if line is not None and not re.search(rf"\bline {line}\b|:{line}\b", err):
            problems.append(f"stderr does not name line {line}")
        if warn is not None and not re.search(warn, err):
            problems.append(f"no per-frame warning matching {warn!r}")
        if expect_rc == 1 and err.count("\n") > 3:
            problems.append("more than one short message")
        status = "ok  " if not problems else "FAIL"
        print(f"{status} {name}: exit {rc}; {err.strip().splitlines()[-1] if err.strip() else '(no stderr)'}")
        if problems:
            failures.append((name, problems, err))

    def rm(rel):
        return lambda d: os.remove(os.path.join(d, rel))

    def write(rel, text):
        def fn(d):
            with open(os.path.join(d, rel), "w") as f:
                f.write(text)
        return fn

    # ---- broken configuration or index: exit 1, file + line + field -------------
    case("missing-camera", rm("camera.yaml"), 1, ["camera.yaml"])
    case("unparsable-camera", write("camera.yaml", "%YAML:1.0\n---\nimage_width: [1920\n"), 1, ["camera.yaml"])
    case("missing-leds", rm("leds.yaml"), 1, ["leds.yaml"])
    case("unparsable-leds", write("leds.yaml", "leds:\n  - { id: L01, position: [0, 0\n"), 1, ["leds.yaml"])
    case("frames-wrong-columns", lambda d: replace_line(os.path.join(d, "frames.csv"), 1, "time,file"), 1,
         ["frames.csv"], line=1)
    case("frames-malformed-row", lambda d: replace_line(os.path.join(d, "frames.csv"), 4, "abc,000002.png"), 1,
         ["frames.csv", "timestamp_ns"], line=4)
    case("frames-non-monotonic", lambda d: replace_line(os.path.join(d, "frames.csv"), 5, "1000000000000,000003.png"), 1,
         ["frames.csv", "timestamp_ns"], line=5)
    case("imu-malformed-row", lambda d: replace_line(os.path.join(d, "imu.csv"), 10, "999890000000,1,0,zero,0"), 1,
         ["imu.csv", "qy"], line=10)
    case("groundtruth-wrong-columns",
         lambda d: replace_line(os.path.join(d, "groundtruth.csv"), 1, "timestamp_ns,x,y,z,qx,qy,qz,qw"), 1,
         ["groundtruth.csv"], line=1)
    case("leds-duplicate-id", lambda d: replace_line(os.path.join(d, "leds.yaml"), lamp_line,
                                                     leds_lines[lamp_line - 1].replace('"L02"', '"L01"')), 1,
         ["leds.yaml", "id"], line=lamp_line)
    case("leds-nan-radius", lambda d: replace_line(os.path.join(d, "leds.yaml"), lamp_line,
                                                   re.sub(r"radius: [0-9.]+", "radius: .nan", leds_lines[lamp_line - 1])), 1,
         ["leds.yaml", "radius"], line=lamp_line)
    case("leds-negative-radius", lambda d: replace_line(os.path.join(d, "leds.yaml"), lamp_line,
                                                        re.sub(r"radius: [0-9.]+", "radius: -0.07", leds_lines[lamp_line - 1])), 1,
         ["leds.yaml", "radius"], line=lamp_line)
    case("camera-zero-focal", lambda d: replace_line(os.path.join(d, "camera.yaml"), k_line,
                                                     cam_lines[k_line - 1].replace("[ 1400,", "[ 0,")), 1,
         ["camera.yaml", "camera_matrix"], line=k_key_line)
    case("camera-nan-line-time", lambda d: edit(os.path.join(d, "camera.yaml"),
                                                lambda t: re.sub(r"line_time_s: .*", "line_time_s: .nan", t)), 1,
         ["camera.yaml", "line_time_s"])
    case("empty-folder", lambda d: [os.remove(os.path.join(d, f)) for f in os.listdir(d) if os.path.isfile(os.path.join(d, f))]
         or shutil.rmtree(os.path.join(d, "frames")), 1, [])

    # ---- bad frames: skipped with a warning, the rest replayed, exit 0 ----------
    def truncate(d):
        p = os.path.join(d, "frames", frames[2])
        with open(p, "rb") as f:
            data = f.read()
        with open(p, "wb") as f:
            f.write(data[: len(data) // 3])
    case("truncated-image", truncate, 0, warn=frames[2])
    case("missing-image", rm(os.path.join("frames", frames[3])), 0, warn=frames[3])
    case("garbage-image", write(os.path.join("frames", frames[4]), "this is not a PNG\n"), 0, warn=frames[4])

    def black(d):
        import struct, zlib
        w, h = 1920, 1080  # an all-black 8-bit grey PNG: no lamp in view
        raw = b"".join(b"\x00" + bytes(w) for _ in range(h))
        chunk = lambda t, b: struct.pack(">I", len(b)) + t + b + struct.pack(">I", zlib.crc32(t + b) & 0xffffffff)
        png = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 0, 0, 0, 0))
               + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))
        with open(os.path.join(d, "frames", frames[5]), "wb") as f:
            f.write(png)
    case("no-lamp-in-view", black, 0, warn=frames[5])
    # The map's lamps blink at other frequencies: every lamp seen is unknown; each
    # frame is reported and skipped.
    case("unknown-lamps", lambda d: edit(os.path.join(d, "leds.yaml"),
                                         lambda t: re.sub(r"frequency_hz: [0-9.]+", "frequency_hz: 4100", t)), 0,
         warn=r"unknown|not in the map")

    if failures:
        print(f"\n{len(failures)} case(s) failed:")
        for name, problems, err in failures:
            print(f"- {name}: {'; '.join(problems)}\n  stderr: {err.strip()[:400]}")
        return 1
    print("all cases passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
