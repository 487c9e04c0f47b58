#!/usr/bin/env bash
# Install the Debian packages demla needs, only those missing: apt-get update runs at most
# once, and only when something is to be installed. Run as root (CI runs as root).
# Usage: scripts/deps.sh [extra-package ...]
set -euo pipefail
packages=(build-essential cmake libeigen3-dev libnlopt-cxx-dev libboost-math-dev libhdf5-dev
          libgtest-dev libcli11-dev libtomlplusplus-dev nlohmann-json3-dev libomp-dev
          hdf5-tools gnuplot-nox parallel "$@")
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "deps: installing ${missing[*]}"
  sudo_cmd=""
  [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
