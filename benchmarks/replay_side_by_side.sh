#!/usr/bin/env bash
# Replay throughput of two builds on one dataset, interleaved on the same machine
# under the same load: frames/s (wall) and the process's CPU time, N rounds.
# usage: benchmarks/replay_side_by_side.sh OLD_APPS_DIR NEW_APPS_DIR DATASET [ROUNDS]
# (e.g. a scratch clone of the previous commit built with `cmake --build --preset apps`)
set -euo pipefail
old="$1" new="$2" data="$3" rounds="${4:-2}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
echo "| round | build | frames/s | CPU s (user+sys) | median error mm | load (1 min) |"
echo "|---|---|---|---|---|---|"
for r in $(seq "$rounds"); do
  for which in old new; do
    bin="$old"; [ "$which" = new ] && bin="$new"
    load="$(cut -d' ' -f1 /proc/loadavg)"
    /usr/bin/time -f "%U %S" -o "$tmp/time" "$bin/vlcloc_replay" "$data" --quiet --report "$tmp/r.json" >/dev/null 2>&1
    python3 - "$tmp/r.json" "$tmp/time" "$r" "$which" "$load" <<'PY'
import json, sys
r = json.load(open(sys.argv[1])); u, s = map(float, open(sys.argv[2]).read().split()[-2:])
print(f"| {sys.argv[3]} | {sys.argv[4]} | {r['frames_per_s']:.1f} | {u + s:.2f} | {r['position_error_mm']['median']:.2f} | {sys.argv[5]} |")
PY
  done
done
