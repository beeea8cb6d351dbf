#!/usr/bin/env bash
# Installs the Debian 12 packages the project needs.  Idempotent: packages already present are
# not fetched again, and apt-get update runs only when something is missing.
set -euo pipefail
packages=(
  build-essential cmake ninja-build pkg-config
  libopenmesh-dev libeigen3-dev nlohmann-json3-dev libsuitesparse-dev libmetis-dev
  libgtest-dev
  python3-dev pybind11-dev python3-numpy python3-pytest
  blender xvfb xauth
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
if [ "$(id -u)" -ne 0 ]; then
  if ! command -v sudo >/dev/null; then
    echo "install-deps: installing packages needs root: run this as root, or install sudo" >&2
    exit 1
  fi
  SUDO=sudo
fi
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
