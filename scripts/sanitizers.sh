#!/usr/bin/env bash
# Sanitizer runs (docs/robustness.md):
#  - asan preset (clang, ASan+UBSan, -fno-sanitize-recover=all): builds and runs the
#    tests of the input-reading, pixel and threading code (list below), fuzz corpus
#    replays included;
#  - tsan preset (clang, TSan): builds only the multi-threaded tests and runs them.
# Usage: scripts/sanitizers.sh [asan|tsan|all]   (default all)
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/setup.sh
vlcloc_install_debian_packages clang libclang-rt-14-dev

what="${1:-all}"
jobs="${VLCLOC_JOBS:-$(nproc)}"

if [ "$what" = all ] || [ "$what" = asan ]; then
  # The tests of the code that reads what other tools wrote or touches raw pixel
  # memory: images, files and CSVs (dataset, robustness, fuzz corpus replays, the
  # replay app on broken datasets), the decoder and simulator (pointer arithmetic,
  # SIMD, strides) and the localizer that joins them. The solver and refinement
  # tests are fixed-size Eigen arithmetic, run in the release build; building them
  # here too would double the sanitizer build for little.
  asan_tests=(test_dataset test_simulator test_decoder test_localizer test_robustness)
  echo "== ASan+UBSan: build (build/asan): ${asan_tests[*]}, the fuzz corpus replays, vlcloc_replay and vlcloc_simulate"
  cmake --preset asan >/dev/null
  replays=()
  for f in tests/fuzz/fuzz_*.cpp; do replays+=("$(basename "$f" .cpp)_replay"); done
  cmake --build --preset asan -j "$jobs" --target "${asan_tests[@]}" vlcloc_replay vlcloc_simulate "${replays[@]}"
  # ctest names: "<executable>:<test case>" (a space after the colon or not).
  regex="^($(IFS='|'; echo "${asan_tests[*]}")):|^fuzz_corpus_|^replay_cli_bad_datasets$"
  ctest --preset asan -R "$regex"
fi

if [ "$what" = all ] || [ "$what" = tsan ]; then
  echo "== TSan: the threaded tests (build/tsan)"
  cmake --preset tsan >/dev/null
  cmake --build --preset tsan -j "$jobs" --target test_localizer
  # The tests that run localize()/replay_dataset on several threads.
  ctest --preset tsan -R 'thread|replay'
fi
