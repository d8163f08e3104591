#!/usr/bin/env bash
# Configures (once) and builds the Release preset; incremental when nothing changed.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/setup.sh
if [ ! -f build/release/CMakeCache.txt ]; then
  cmake --preset release >/dev/null
fi
cmake --build --preset release -j"$(nproc)"
