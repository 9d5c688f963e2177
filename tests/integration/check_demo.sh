#!/usr/bin/env bash
# check_demo.sh TNM WORK: runs the demo job twice (two stores), checks the summary,
# info, exports (with ogrinfo) and that both runs wrote byte-identical tiles.
set -euo pipefail
TNM=$1; WORK=$2
cd "$WORK"
"$TNM" run demo1.yaml --threads 1 | tee run1.txt
"$TNM" run demo2.yaml --threads 2 > run2.txt
grep -q "store written to" run1.txt
cmp demo1/tiles/0_0.tnt demo2/tiles/0_0.tnt
"$TNM" info demo1 | tee info.txt
"$TNM" info demo1 --json > info.json
python3 -c "import json,sys; m=json.load(open('info.json')); assert len(m['levels'])>=2, m['levels']; \
  assert all(l['max_error'] <= l['tolerance'] + 1e-6 for l in m['levels']); print('levels', len(m['levels']))"
"$TNM" export demo1 --level 0 --format ply -o exp/l0.ply
head -c 200 exp/l0.ply | grep -aq "element vertex"
"$TNM" export demo1 --tolerance 1e9 --format gpkg -o exp/coarse.gpkg
ogrinfo -so -al exp/coarse.gpkg > ogr.txt
grep -q "Layer name: terrain" ogr.txt
grep -q "Layer name: rivers" ogr.txt
grep -q "Layer name: nodes" ogr.txt
echo "demo checks passed"
