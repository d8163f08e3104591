#!/usr/bin/env bash
# Configures (once) and builds the Release preset; incremental when nothing changed.
# Usage: scripts/build.sh [BUILD_PRESET]: release (default: everything, tests
# included) or apps (the library and the apps only, for scripts/example.sh); both
# share build/release, so one builds on what the other built.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/setup.sh
preset="${1:-release}"
if [ ! -f build/release/CMakeCache.txt ]; then
  echo "== configuring build/release"
  cmake --preset release >/dev/null
fi
echo "== building ($preset preset) on $(nproc) cores"
cmake --build --preset "$preset" -j"$(nproc)"
