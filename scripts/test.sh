#!/usr/bin/env bash
# The whole test suite: installs what is missing, builds, runs every C++ test
# (ctest), then installs the Python package into a venv under build/ with
# `pip install .` and runs its pytest suite, then the sanitizer builds and short
# fuzz runs.
set -euo pipefail
cd "$(dirname "$0")/.."
# Packages and the compiler cache (setup.sh exports its settings for pip's build too).
source scripts/setup.sh
bash scripts/build.sh
ctest --preset release

echo "== Python: pip install . into build/venv, then pytest"
if [ ! -x build/venv/bin/python ]; then
  python3 -m venv build/venv
fi
pip_q=(-q --disable-pip-version-check)
build/venv/bin/pip install "${pip_q[@]}" numpy pytest matplotlib
# scikit-build-core keeps its build folder in build/<wheel tag>, so this is incremental.
CMAKE_BUILD_PARALLEL_LEVEL="$(nproc)" build/venv/bin/pip install "${pip_q[@]}" .
build/venv/bin/python -m pytest -q tests/python

# Robustness (docs/robustness.md): the input, pixel and localizer tests under ASan+UBSan, the threaded
# replay under TSan, then a short libFuzzer run of every fuzz target.
# VLCLOC_QUICK=1 skips these (a local edit-test loop).
if [ "${VLCLOC_QUICK:-0}" != 1 ]; then
  bash scripts/sanitizers.sh all
  bash scripts/fuzz.sh "${VLCLOC_FUZZ_SECONDS:-20}"
fi
