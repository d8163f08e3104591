"""The committed stub python/vlcloc/_core.pyi is exactly what the pinned pybind11-stubgen
generates from the built module (regenerate with scripts/update_stub.sh)."""

import difflib
import importlib.metadata
import pathlib
import subprocess
import sys

import pytest

import vlcloc

ROOT = pathlib.Path(__file__).resolve().parents[2]
# The pin lives in tests/python/requirements.txt (scripts/test.sh installs from it).
STUBGEN_VERSION = next(line.split("==")[1].strip() for line in (ROOT / "tests/python/requirements.txt").read_text().splitlines()
                       if line.startswith("pybind11-stubgen=="))


def test_committed_stub_is_the_generated_one(tmp_path):
    pytest.importorskip("pybind11_stubgen")
    assert importlib.metadata.version("pybind11-stubgen") == STUBGEN_VERSION, "tests/python/requirements.txt pins another version"
    if "site-packages" not in pathlib.Path(vlcloc.__file__).parts:
        pytest.skip("the stub is generated from the pip-installed module (pybind11 pinned in pyproject.toml)")
    subprocess.run([sys.executable, "-m", "pybind11_stubgen", "vlcloc._core", "-o", str(tmp_path),
                    "--numpy-array-use-type-var"], check=True, cwd=tmp_path)
    generated = tmp_path / "vlcloc" / "_core.pyi"
    if not generated.exists():
        generated = tmp_path / "vlcloc" / "_core" / "__init__.pyi"
    committed = ROOT / "python" / "vlcloc" / "_core.pyi"
    diff = list(difflib.unified_diff(committed.read_text().splitlines(True), generated.read_text().splitlines(True),
                                     "committed", "generated", n=1))
    assert not diff, "the stub is out of date: bash scripts/update_stub.sh\n" + "".join(diff[:60])
