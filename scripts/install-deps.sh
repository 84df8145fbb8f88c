#!/usr/bin/env bash
# Installs the Debian 12 packages splitsph needs, only those missing.
set -euo pipefail
pkgs=(build-essential cmake ninja-build pkg-config libopenmpi-dev openmpi-bin libmetis-dev
      libhdf5-openmpi-dev libeigen3-dev libyaml-cpp-dev libcli11-dev libgtest-dev googletest
      python3-numpy python3-h5py python3-matplotlib)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all packages present"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
$SUDO apt-get update -q
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
