#!/usr/bin/env bash
# check_demo.sh TNM WORK: runs the demo job twice (two stores), checks the summary,
# info, exports (with ogrinfo) and that both runs wrote byte-identical tiles.
set -euo pipefail
TNM=$1; WORK=$2
cd "$WORK"
# SOURCE_DATE_EPOCH: the GeoPackage's dates too are the same in both runs.
SOURCE_DATE_EPOCH=1766361600 "$TNM" run demo1.yaml --threads 1 | tee run1.txt
SOURCE_DATE_EPOCH=1766361600 "$TNM" run demo2.yaml --threads 2 > run2.txt
grep -q "store written to" run1.txt
diff -r demo1/tiles demo2/tiles     # 1 and 2 threads: byte-identical tiles
diff -r demo1/borders demo2/borders
ls demo1/exports/*.gpkg > /dev/null
diff -r demo1/exports demo2/exports # ... and exports
# Second-round tiles built ahead of their borders whenever one can be (one thread): some
# builds are taken, some dropped (a neighbour's vetoes then changed a border), and the
# store is the same. With more vetoes than the demo has now (TNM_TEST_NO_LATE_REMOVALS:
# no retries of a blocked border removal; TNM_TEST_NO_NEAR_SAMPLES: border profiles that
# do not know the samples beside their lines), so that both happen.
sed -e "s#output: [^,}]*#output: $WORK/demo_ahead#" demo1.yaml > demo_ahead.yaml
sed -e "s#output: [^,}]*#output: $WORK/demo_more_vetoes#" demo1.yaml > demo_more_vetoes.yaml
rm -rf demo_ahead demo_more_vetoes
TNM_TEST_NO_LATE_REMOVALS=1 TNM_TEST_NO_NEAR_SAMPLES=1 "$TNM" run demo_more_vetoes.yaml --threads 1 > /dev/null 2>&1
TNM_TEST_NO_LATE_REMOVALS=1 TNM_TEST_NO_NEAR_SAMPLES=1 TNM_TEST_AHEAD_FIRST=1 "$TNM" --log-level debug run demo_ahead.yaml --threads 1 > /dev/null 2> ahead.txt
diff -r demo_more_vetoes/tiles demo_ahead/tiles
diff -r demo_more_vetoes/borders demo_ahead/borders
diff <(grep -v '"config_hash"' demo_more_vetoes/manifest.json) <(grep -v '"config_hash"' demo_ahead/manifest.json)  # (output path)
built=$(grep -c 'built ahead of its borders in' ahead.txt || true)
taken=$(grep -c 'samples, built ahead' ahead.txt || true)
echo "built ahead $built, taken $taken"
if [[ $taken -lt 1 || $built -le $taken ]]; then echo "expected builds ahead both taken and dropped"; exit 1; fi
# The same with every tile's construction kept for its next evaluation on the thread
# (TNM_TEST_KEEP): builds from a kept construction give the same store.
sed -e "s#output: [^,}]*#output: $WORK/demo_kept#" demo1.yaml > demo_kept.yaml
rm -rf demo_kept
TNM_TEST_NO_LATE_REMOVALS=1 TNM_TEST_NO_NEAR_SAMPLES=1 TNM_TEST_AHEAD_FIRST=1 TNM_TEST_KEEP=1 "$TNM" --log-level debug run demo_kept.yaml --threads 1 > /dev/null 2> kept.txt
diff -r demo_more_vetoes/tiles demo_kept/tiles
diff -r demo_more_vetoes/borders demo_kept/borders
diff <(grep -v '"config_hash"' demo_more_vetoes/manifest.json) <(grep -v '"config_hash"' demo_kept/manifest.json)
kept=$(grep -c 'kept from its last build' kept.txt || true)
echo "built from a kept construction $kept"
if [[ $kept -lt 1 ]]; then echo "expected builds from a kept construction"; exit 1; fi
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
for k in 0 4; do
  "$TNM" export demo1 --level $k --format ply -o exp/l$k-all.ply > /dev/null
  python3 "$(dirname "$0")/check_watertight.py" exp/l$k-all.ply 0 0 0 0 demo1   # no crack on any tile border
done
echo "demo checks passed"
