#!/usr/bin/env bash
# The whole test suite: installs what is missing, builds, runs every C++ test
# (ctest), then runs the README's Python commands in a fresh venv under build/
# (`pip install ".[examples]"`, the walk example) and the pytest suite, then the
# sanitizer builds and short fuzz runs.
set -euo pipefail
cd "$(dirname "$0")/.."
# Packages and the compiler cache (setup.sh exports its settings for pip's build too).
source scripts/setup.sh
bash scripts/build.sh
# Style of what the last commit changed: formatting of its lines, file and function sizes.
bash scripts/lint.sh
ctest --preset release

echo "== Python: the README's commands as written in a fresh venv (build/venv), then pytest"
# scikit-build-core keeps its build folder in build/<wheel tag>, so the install is incremental.
python3 tests/readme/run_readme_commands.py build/venv build/readme
build/venv/bin/pip install -q --disable-pip-version-check -r tests/python/requirements.txt
build/venv/bin/python -m pytest -q tests/python

# Robustness (docs/robustness.md): the input, pixel and localizer tests under ASan+UBSan, the threaded
# replay under TSan, then a short libFuzzer run of every fuzz target.
# VLCLOC_QUICK=1 skips these (a local edit-test loop).
if [ "${VLCLOC_QUICK:-0}" != 1 ]; then
  bash scripts/sanitizers.sh all
  bash scripts/fuzz.sh "${VLCLOC_FUZZ_SECONDS:-20}"
fi
