#!/usr/bin/env bash
# Sanitizer runs (docs/robustness.md):
#  - asan preset (clang, ASan+UBSan, -fno-sanitize-recover=all): builds everything
#    and runs the whole ctest suite, fuzz corpus replays included;
#  - tsan preset (clang, TSan): builds only the multi-threaded tests and runs them.
# Usage: scripts/sanitizers.sh [asan|tsan|all]   (default all)
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/setup.sh
vlcloc_install_debian_packages clang libclang-rt-14-dev

what="${1:-all}"
jobs="${VLCLOC_JOBS:-$(nproc)}"

if [ "$what" = all ] || [ "$what" = asan ]; then
  echo "== ASan+UBSan: build (build/asan) and the whole ctest suite"
  cmake --preset asan >/dev/null
  cmake --build --preset asan -j "$jobs"
  # find_package_consumer builds an outside project against the installed static
  # libraries without the sanitizer runtime (it would not link); the release run covers it.
  ctest --preset asan -E find_package_consumer
fi

if [ "$what" = all ] || [ "$what" = tsan ]; then
  echo "== TSan: the threaded tests (build/tsan)"
  cmake --preset tsan >/dev/null
  cmake --build --preset tsan -j "$jobs" --target test_localizer
  # The tests that run localize()/replay_dataset on several threads.
  ctest --preset tsan -R 'thread|replay'
fi
