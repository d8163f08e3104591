#!/usr/bin/env bash
# The main job on a built-in example: installs what is missing, builds, runs.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
./build/release/apps/vlcloc_demo
