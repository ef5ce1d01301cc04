#!/usr/bin/env bash
# Installs the Debian 12 packages vedem needs (as root; uses sudo when not root). Idempotent:
# does nothing when everything is present.
set -euo pipefail
packages=(
  build-essential cmake pkg-config clang-format
  libsundials-dev libsuitesparse-dev libeigen3-dev libopenblas0-pthread
  catch2 voro++-dev libtomlplusplus-dev libcli11-dev nlohmann-json3-dev libnlopt-cxx-dev
  gnuplot-nox
  libopenmpi-dev openmpi-bin
  libpetsc-real-dev
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
