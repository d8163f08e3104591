#!/usr/bin/env bash
# The main job on a built-in example: installs what is missing, builds, simulates
# an example dataset on first use (a walk under a lamp grid), replays it and
# prints the summary; the trajectory, report and error plot land in build/example/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh apps   # the library and the apps; scripts/test.sh builds the rest
bin=build/release/apps
data=build/example/grid-walk
if [ ! -f "$data/frames.csv" ]; then
  echo "== simulating the example dataset (first use): $data"
  rm -rf "$data"
  "$bin/vlcloc_simulate" --preset grid-walk --out "$data" --seed 1
fi
echo "== vlcloc_replay $data"
"$bin/vlcloc_replay" "$data" --out build/example/trajectory.tum --csv build/example/frames.csv \
  --report build/example/report.json --plot build/example/errors.png
