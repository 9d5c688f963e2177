#!/usr/bin/env bash
# Configures and builds tnm in Release into build/ (after installing what is missing).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release ${TNM_CMAKE_ARGS:-}
cmake --build build -j "$(nproc)"
