#!/usr/bin/env bash
# check_kept.sh TNM TNM_BENCH WORK: a tile evaluated again from the construction its
# thread kept (pipeline/tiled_job.cpp `Construction`) gives the store a fresh
# construction gives. Two generated jobs with vetoes (a raster, 3 x 3 tiles; scattered
# points, 4 x 4 tiles) run plainly at 1 thread, and with every tile's construction kept
# (TNM_TEST_KEEP=1) at 1 thread building ahead first and at 2 threads (where the tiles
# also run in another order); tiles, borders and manifest are byte-identical, and some
# builds came from a kept construction.
set -euo pipefail
TNM=$1; BENCH=$2; WORK=$3
# Border profiles that do not know the samples beside their lines: the points job then
# has the vetoes (and so the evaluations from a kept construction) this test is about.
export TNM_TEST_NO_NEAR_SAMPLES=1
rm -rf "$WORK"; mkdir -p "$WORK"
kept=0
for spec in "1 524288 3" "6 262144 4 --points"; do
  set -- $spec
  dir="$WORK/job$1"
  cfg=$("$BENCH" --gen-tiled "$dir" "$2" "$3" --seed "$1" ${4:-})
  for v in plain keep1 keep2; do
    sed -e "s#output: [^,}]*#output: $dir/$v#" "$cfg" > "$dir/$v.yaml"
  done
  "$TNM" run "$dir/plain.yaml" --threads 1 --progress none > "$dir/plain.log" 2>&1 || { cat "$dir/plain.log"; exit 1; }
  grep -q "border vetoes" "$dir/plain.log" || { echo "job$1: expected border vetoes"; exit 1; }
  TNM_TEST_KEEP=1 TNM_TEST_AHEAD_FIRST=1 "$TNM" --log-level debug run "$dir/keep1.yaml" --threads 1 --progress none \
    > /dev/null 2> "$dir/keep1.log" || { tail "$dir/keep1.log"; exit 1; }
  TNM_TEST_KEEP=1 "$TNM" --log-level debug run "$dir/keep2.yaml" --threads 2 --progress none \
    > /dev/null 2> "$dir/keep2.log" || { tail "$dir/keep2.log"; exit 1; }
  for v in keep1 keep2; do
    diff -r "$dir/plain/tiles" "$dir/$v/tiles"
    diff -r "$dir/plain/borders" "$dir/$v/borders"
    diff <(grep -v '"config_hash"' "$dir/plain/manifest.json") <(grep -v '"config_hash"' "$dir/$v/manifest.json")
    n=$(grep -c 'kept from its last build' "$dir/$v.log" || true)
    echo "job$1 $v: $n builds from a kept construction, store identical"
    kept=$((kept + n))
  done
done
if [[ $kept -lt 2 ]]; then echo "expected builds from a kept construction"; exit 1; fi
echo "kept construction checks passed"
