#!/usr/bin/env bash
# check_qa_generated.sh TNM TNM_BENCH WORK: the bench's generated tiled job (a fractal
# DEM with rivers following it downhill, lakes, and sampled roads bridging the rivers,
# 3 x 3 tiles) passes `tnm qa`: flat lakes, rivers not uphill, every bridge deck at or
# above its water, watertight borders, errors within the tolerances.
set -euo pipefail
TNM=$1; BENCH=$2; WORK=$3
rm -rf "$WORK"
"$BENCH" --gen-tiled "$WORK" 524288 3 > /dev/null
cd "$WORK"
"$TNM" run job.yaml --threads 2 > run.txt 2>&1 || { cat run.txt; exit 1; }
"$TNM" qa out -o qa --no-render | tee qa.txt
head -1 qa.txt | grep -qx "PASS"
python3 - <<'PY'
import json
r = json.load(open("qa/report.json"))
hy = r["hydrology"]
assert hy["bridges"]["count"] > 0, "the generated job has no bridge"
assert hy["crossings_without_bridge"] == 0, hy["crossings_without_bridge"]
assert all(b["clearance"] >= 0 for b in hy["bridges"]["list"]), hy["bridges"]["list"]
assert hy["lakes"]["links"] > 0 and hy["rivers"]["links"] > 0
print("generated job qa ok:", hy["bridges"]["count"], "bridges,", r["status_line"])
PY
