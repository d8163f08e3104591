#!/usr/bin/env bash
# Short libFuzzer runs of every fuzz target (docs/robustness.md), built in the asan
# preset (clang, ASan+UBSan). Each target starts from its seed corpus
# tests/fuzz/corpus/<target>/ plus what earlier runs found (build/fuzz-corpus/<target>/,
# kept between runs); a crash, leak, timeout or OOM fails the script and leaves the
# reproducer in build/fuzz-artifacts/<target>/.
# Usage: scripts/fuzz.sh [seconds per target, default 30] [target ...]
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/setup.sh
vlcloc_install_debian_packages clang libclang-rt-14-dev

seconds="${1:-30}"
shift || true
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  targets=(camera_yaml leds_yaml dataset_csv decoder_image decoder_raw png_read)
fi
jobs="${VLCLOC_JOBS:-$(nproc)}"

cmake --preset asan >/dev/null
cmake --build --preset asan -j "$jobs" --target "${targets[@]/#/fuzz_}"

export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
status=0
summary=()
for t in "${targets[@]}"; do
  work="build/fuzz-corpus/$t"
  art="build/fuzz-artifacts/$t"
  mkdir -p "$work" "$art"
  log="build/fuzz-artifacts/$t.log"
  echo "== fuzz_$t for ${seconds}s"
  if build/asan/tests/fuzz/fuzz_"$t" "$work" "tests/fuzz/corpus/$t" -max_total_time="$seconds" \
      -timeout=20 -rss_limit_mb=2560 -max_len=131072 -print_final_stats=1 \
      -artifact_prefix="$art/" >"$log" 2>&1; then
    result="ok"
  else
    result="FAILED (see $log and $art/)"
    status=1
    tail -40 "$log"
  fi
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*' || echo "?")
  summary+=("$(printf '%-16s %10s execs %6s edges  %s' "$t" "$runs" "$cov" "$result")")
done
echo "== fuzz summary (${seconds}s per target)"
printf '%s\n' "${summary[@]}"
exit $status
