#!/usr/bin/env bash
# Regenerates python/vlcloc/_core.pyi from the built module with the pinned
# pybind11-stubgen (tests/python/test_stub.py fails when the committed stub differs).
# Builds and installs the package into build/venv as scripts/test.sh does.
# Usage: scripts/update_stub.sh
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/setup.sh
stubgen_version=$(python3 -c 'import ast,sys; t=ast.parse(open("tests/python/test_stub.py").read()); print(next(n.value.value for n in t.body if isinstance(n, ast.Assign) and n.targets[0].id == "STUBGEN_VERSION"))')
[ -x build/venv/bin/python ] || python3 -m venv build/venv
build/venv/bin/pip install -q --disable-pip-version-check . "pybind11-stubgen==$stubgen_version"
out=$(mktemp -d)
(cd "$out" && "$OLDPWD/build/venv/bin/python" -m pybind11_stubgen vlcloc._core -o "$out/stubs" --numpy-array-use-type-var)
gen="$out/stubs/vlcloc/_core.pyi"
[ -f "$gen" ] || gen="$out/stubs/vlcloc/_core/__init__.pyi"
cp "$gen" python/vlcloc/_core.pyi
rm -rf "$out"
echo "python/vlcloc/_core.pyi regenerated (pybind11-stubgen $stubgen_version)"
