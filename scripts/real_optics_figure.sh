#!/usr/bin/env bash
# docs/figures/real_optics.png: one render per real-optics class (docs/simulator.md
# "Real optics"), made by benchmarks/real_optics_accuracy --figure.
#   scripts/real_optics_figure.sh [build dir, default build/bench]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/bench}
if [ ! -d "$build" ]; then cmake --preset bench >/dev/null; fi
cmake --build "$build" -j2 --target real_optics_accuracy
"$build/benchmarks/real_optics_accuracy" --figure docs/figures/real_optics.png
echo "wrote docs/figures/real_optics.png"
