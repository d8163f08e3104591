#!/usr/bin/env bash
# Installs what vlcloc needs from Debian bookworm's packages, only what is missing,
# so it is quick when nothing changed. Sourced by example.sh and test.sh.
set -euo pipefail

VLCLOC_DEBIAN_PACKAGES=(
  cmake ninja-build g++ pkg-config
  libeigen3-dev libopencv-dev libceres-dev libyaml-cpp-dev libdeflate-dev libspng-dev
  catch2 libbenchmark-dev pybind11-dev
  python3 python3-venv python3-dev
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
