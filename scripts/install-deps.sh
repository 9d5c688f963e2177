#!/usr/bin/env bash
# Installs the Debian 12 packages tnm needs to build and test, if any is missing.
# Run as root (or with sudo). Safe to run again: it does nothing when all are there.
set -euo pipefail
PACKAGES=(
  build-essential cmake ninja-build ccache pkg-config
  libcgal-dev libgmp-dev libmpfr-dev libboost-dev
  libgdal-dev gdal-bin libtbb-dev libgeographiclib-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libspdlog-dev libfmt-dev
  libtinygltf-dev zlib1g-dev proj-data  # proj-data: the EGM96 grid for glb heights
  chromium  # headless: the 3D Tiles test (CesiumJS) and the QA report test (check_qa_html.sh)
)
# node and npm (the glTF validator and the CesiumJS test, tests/browser): Debian's
# packages unless a node with npm is already installed (e.g. from another source,
# whose nodejs package would conflict with Debian's npm).
if ! command -v npm >/dev/null 2>&1; then
  PACKAGES+=(nodejs npm)
fi
missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
