#!/usr/bin/env bash
# Installs what vlcloc needs from Debian bookworm's packages, only what is missing,
# so it is quick when nothing changed. Sourced by example.sh and test.sh.
set -euo pipefail

VLCLOC_DEBIAN_PACKAGES=(
  cmake ninja-build g++ pkg-config
  libeigen3-dev libopencv-dev libceres-dev libyaml-cpp-dev libdeflate-dev libspng-dev
  libavcodec-dev libavformat-dev libswscale-dev
  catch2 libbenchmark-dev pybind11-dev
  python3 python3-venv python3-dev
  ccache
)

vlcloc_install_debian_packages() {
  local missing=()
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  local sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  echo "== installing Debian packages: ${missing[*]}"
  echo "   (with their dependencies; a few minutes on a fresh machine)"
  echo "== apt-get update"
  $sudo apt-get update -qq
  # Progress: one line per package set up, numbered against apt's own count.
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y --no-install-recommends "${missing[@]}" |
    awk '/newly installed/ { total = $3 + $1; print "   " $0; fflush() }
         /^Setting up / { n++; printf "   [%d/%s] %s\n", n, total ? total : "?", $3; fflush() }'
}

vlcloc_install_debian_packages "${VLCLOC_DEBIAN_PACKAGES[@]}"

# Compiler cache: a rebuild after a small change and a second build tree of the
# same sources (pip's build/<wheel tag> beside build/release) reuse the objects
# already compiled (paths made relative to the repository). Only when the caller has
# not chosen a launcher; read at configure time (a tree configured before keeps what
# it had). ccache keys an object on the compiler's name too, and scikit-build-core
# sets CXX to Python's sysconfig compiler (g++) when CXX is unset while CMake alone
# picks c++: one name for both, so that pip's tree hits the release tree's objects.
export CC="${CC:-gcc}" CXX="${CXX:-g++}"
if command -v ccache >/dev/null 2>&1 && [ -z "${CMAKE_CXX_COMPILER_LAUNCHER:-}" ]; then
  export CMAKE_CXX_COMPILER_LAUNCHER=ccache CMAKE_C_COMPILER_LAUNCHER=ccache
  export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)}"
  export CCACHE_SLOPPINESS="${CCACHE_SLOPPINESS:-include_file_mtime,include_file_ctime,time_macros}"
fi
