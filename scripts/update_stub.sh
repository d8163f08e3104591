#!/usr/bin/env bash
# Regenerates python/vlcloc/_core.pyi from the built module with the pinned
# pybind11-stubgen of tests/python/requirements.txt (tests/python/test_stub.py fails when the committed stub differs).
# Builds and installs the package into build/venv as scripts/test.sh does.
# Usage: scripts/update_stub.sh
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/setup.sh
[ -x build/venv/bin/python ] || python3 -m venv build/venv
build/venv/bin/pip install -q --disable-pip-version-check . -r tests/python/requirements.txt
out=$(mktemp -d)
(cd "$out" && "$OLDPWD/build/venv/bin/python" -m pybind11_stubgen vlcloc._core -o "$out/stubs" --numpy-array-use-type-var)
gen="$out/stubs/vlcloc/_core.pyi"
[ -f "$gen" ] || gen="$out/stubs/vlcloc/_core/__init__.pyi"
cp "$gen" python/vlcloc/_core.pyi
rm -rf "$out"
echo "python/vlcloc/_core.pyi regenerated ($(build/venv/bin/pip show pybind11-stubgen | grep ^Version))"
