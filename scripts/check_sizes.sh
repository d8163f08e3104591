#!/usr/bin/env bash
# Size limits of the library's code (issue: no source or header file over 700
# lines, no function over 120 lines): file lengths by wc, function lengths by
# clang-tidy's readability-function-size (.clang-tidy: LineThreshold 120, lines of
# the body); binding functions (bindings/*.cpp, bind_*) <= 300 lines by counting.
#
#   scripts/check_sizes.sh [build dir with compile_commands.json] [files...]
#
# Default files: the decoder's (src/decoder.cpp, src/decoder/, src/stripe_fit.cpp,
# include/vlcloc/decoder.hpp). The build dir is configured with
# CMAKE_EXPORT_COMPILE_COMMANDS=ON if it has no compile_commands.json (default
# build/release). Exit status 1 when a limit is exceeded.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/setup.sh
vlcloc_install_debian_packages clang-tidy

build=${1:-build/release}
shift || true
files=("$@")
if [ ${#files[@]} -eq 0 ]; then
  files=(src/decoder.cpp src/decoder/*.cpp src/decoder/*.hpp src/stripe_fit.cpp include/vlcloc/decoder.hpp)
fi
if [ ! -f "$build/compile_commands.json" ]; then
  cmake -S . -B "$build" -DCMAKE_EXPORT_COMPILE_COMMANDS=ON >/dev/null
fi

status=0
for f in "${files[@]}"; do
  n=$(wc -l <"$f")
  if [ "$n" -gt 700 ]; then
    echo "$f: $n lines (limit 700)"
    status=1
  fi
done

# clang-tidy takes translation units; headers are checked through the .cpp files
# that include them (HeaderFilterRegex: the files given).
sources=()
for f in "${files[@]}"; do
  case "$f" in *.cpp) sources+=("$f") ;; esac
done
lib_sources=()
for f in "${sources[@]}"; do
  case "$f" in bindings/*) ;; *) lib_sources+=("$f") ;; esac
done
# GCC 12 compiles C++17 without a -std flag, so compile_commands.json names none, while
# clang-tidy 14 defaults to C++14 (and parsing fails): the standard is given here. A
# file that does not parse is an error, never a silent pass.
if [ ${#lib_sources[@]} -gt 0 ]; then
  out=$(clang-tidy -p "$build" --quiet --extra-arg=-std=c++17 "${lib_sources[@]}" 2>&1 || true)
  if grep -q "Error while processing" <<<"$out"; then
    grep -E "error:|Error while processing" <<<"$out" | head -20
    echo "clang-tidy could not parse the files above: function sizes not checked"
    status=1
  fi
  if grep -q "readability-function-size" <<<"$out"; then
    grep -A2 "readability-function-size" <<<"$out"
    status=1
  fi
fi
# The Python module is not in the release build's compile_commands.json: a bind_*
# function's length is counted from its opening line to the closing brace.
for f in "${sources[@]}"; do
  case "$f" in bindings/*) ;; *) continue ;; esac
  awk -v f="$f" '/^void bind_[a-z_]*\(py::module_& m\) \{/ { name = $2; sub(/\(.*/, "", name); start = NR }
                 start && /^}/ { n = NR - start - 1; if (n > 300) { print f ": " name " is " n " lines (limit 300)"; bad = 1 }; start = 0 }
                 END { exit bad }' "$f" || status=1
done
[ $status -eq 0 ] && echo "sizes ok: ${#files[@]} files <= 700 lines, no function over 120 lines, no binding function over 300"
exit $status
