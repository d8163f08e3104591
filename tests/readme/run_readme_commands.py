#!/usr/bin/env python3
"""Runs the README's Python commands as written, in a fresh venv.

The README's "From Python" section has one ```sh block: the install line and
the example line. Each command is run with bash from the repository root with
the venv's bin/ first on PATH (what `source VENV/bin/activate` does), so the
test fails when a command as written fails (a missing extra, a wrong path).
Files a command writes into the repository root are moved into OUT_DIR.

usage: run_readme_commands.py VENV_DIR OUT_DIR
"""
import os
import re
import shutil
import subprocess
import sys
import time
import venv
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def python_commands(readme: str) -> list:
    section = readme.split("## From Python", 1)[1].split("\n## ", 1)[0]
    block = re.search(r"```sh\n(.*?)```", section, re.S)
    if not block:
        sys.exit("README.md: no ```sh block in 'From Python'")
    cmds = []
    for line in block.group(1).splitlines():
        line = re.sub(r"\s+#.*$", "", line).strip()  # a trailing comment (after a space)
        if line:
            cmds.append(line)
    if not any(c.startswith("pip install") for c in cmds) or not any(c.startswith("python ") for c in cmds):
        sys.exit(f"README.md: expected a pip install and a python command, found {cmds}")
    return cmds


def main() -> int:
    venv_dir, out_dir = Path(sys.argv[1]).resolve(), Path(sys.argv[2]).resolve()
    cmds = python_commands((ROOT / "README.md").read_text())
    print(f"== fresh venv {venv_dir}", flush=True)
    venv.EnvBuilder(clear=True, with_pip=True).create(venv_dir)
    env = dict(os.environ, VIRTUAL_ENV=str(venv_dir), PATH=f"{venv_dir / 'bin'}:{os.environ['PATH']}")
    env.setdefault("CMAKE_BUILD_PARALLEL_LEVEL", str(os.cpu_count() or 2))
    env["PIP_DISABLE_PIP_VERSION_CHECK"] = "1"
    before = set(os.listdir(ROOT))
    out_dir.mkdir(parents=True, exist_ok=True)
    failed = 0
    for c in cmds:
        print(f"== README: {c}", flush=True)
        t0 = time.time()
        r = subprocess.run(["bash", "-c", c], cwd=ROOT, env=env)
        print(f"   exit {r.returncode} after {time.time() - t0:.0f} s", flush=True)
        failed += r.returncode != 0
    for name in set(os.listdir(ROOT)) - before:
        if name != "build":
            shutil.move(str(ROOT / name), str(out_dir / name))
    print(f"{len(cmds) - failed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
