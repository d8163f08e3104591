#!/usr/bin/env bash
# Style checks on what a change touched (CI runs it from scripts/test.sh):
#  - clang-format (.clang-format) on the changed lines of C++ files (git clang-format);
#  - scripts/check_sizes.sh on the changed library files: <= 700 lines a file, and
#    clang-tidy's readability-function-size (<= 120 lines a function).
# Usage: scripts/lint.sh [BASE]   (default HEAD~1: what the last commit changed)
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/setup.sh
vlcloc_install_debian_packages clang-format clang-tidy

base="${1:-HEAD~1}"
if ! git rev-parse --verify -q "$base^{commit}" >/dev/null; then
  echo "lint: no commit $base (a shallow clone?): nothing to compare with"
  exit 0
fi
status=0

echo "== clang-format: the lines changed since $base"
fmt=$(git clang-format --diff --extensions cpp,hpp "$base" -- src include apps bindings tests benchmarks 2>&1 || true)
if [ -n "$fmt" ] && ! grep -qE "^(no modified files to format|clang-format did not modify any files)" <<<"$fmt"; then
  echo "$fmt"
  echo "lint: the change is not formatted (fix: git clang-format $base)"
  status=1
fi

echo "== sizes: the changed library and binding files (<= 700 lines, no function over 120, no binding over 300)"
mapfile -t changed < <(git diff --name-only --diff-filter=AM "$base" -- 'src/*.cpp' 'src/*.hpp' 'include/vlcloc/*.hpp' \
                         'include/vlcloc/solvers/*.hpp' 'bindings/*.cpp')
if [ ${#changed[@]} -gt 0 ]; then
  bash scripts/check_sizes.sh build/release "${changed[@]}" || status=1
else
  echo "no library file changed"
fi
exit $status
