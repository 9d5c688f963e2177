#!/usr/bin/env bash
# Quick start (a): install what is missing, build in Release, run the demo job
# (configs/demo.yaml over ../shared/data) and show the store it wrote.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
./build/src/app/tnm run configs/demo.yaml
./build/src/app/tnm info out/demo
