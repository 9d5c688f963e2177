#!/usr/bin/env bash
# check_resume.sh TNM WORK: resume and incremental update on a 4 x 3 tiled synthetic job
# (synthetic_job.py). `tnm run --resume` must rebuild exactly the tiles and borders whose
# inputs changed, and the store must then be byte-identical to a fresh full run:
#  - nothing changed: 0 tiles and 0 borders built;
#  - job.threads and job.output-independent edits: nothing rebuilt;
#  - a DEM bump inside tile 1_1 (away from every border strip): tile 1_1 only;
#  - a DEM bump on the line between tiles 1_1 and 2_1: those 2 tiles and border V_2_1;
#  - a vertex of road 4 (inside tile 1_1) moved: tile 1_1 only;
#  - a tolerance changed: everything.
set -euo pipefail
TNM=$1; WORK=$2; HERE=$(cd "$(dirname "$0")" && pwd)
rm -rf "$WORK"; mkdir -p "$WORK"; cd "$WORK"
gen() {  # gen [synthetic_job.py options]: rewrite the inputs
  python3 "$HERE/synthetic_job.py" . "$@"
  gdal_translate -q -a_srs EPSG:32633 -of GTiff dem.asc dem.tif
}
counts() {  # counts LOG: "built reused failed borders_built borders_reused"
  sed -nE 's/^  tiles +([0-9]+) built, ([0-9]+) unchanged.*, ([0-9]+) failed.*/\1 \2 \3/p' "$1" | tr '\n' ' '
  sed -nE 's/^  borders +([0-9]+) built, ([0-9]+) unchanged.*/\1 \2/p' "$1"
}
expect() {  # expect LOG "built reused failed borders_built borders_reused"
  local got; got=$(counts "$1")
  if [ "$got" != "$2" ]; then echo "FAIL: $1: tiles/borders '$got', expected '$2'"; cat "$1"; exit 1; fi
  echo "ok: $1: $got"
}
same_as_fresh() {  # the store equals a fresh full run of the same inputs
  rm -rf out/resumed; mv out/job out/resumed
  "$TNM" run job.yaml > fresh.txt 2>&1
  diff -r out/resumed out/job
  expect fresh.txt "12 0 0 31 0"
}

gen
"$TNM" run job.yaml > full.txt 2>&1
expect full.txt "12 0 0 31 0"
cp -r out/job out/first
"$TNM" run job.yaml --resume > r0.txt 2>&1
expect r0.txt "0 12 0 0 31"
diff -r out/first out/job
# Without --resume everything is rebuilt, to the same bytes.
"$TNM" run job.yaml > r1.txt 2>&1
expect r1.txt "12 0 0 31 0"
diff -r out/first out/job
# Threads do not change a tile.
"$TNM" run job.yaml --resume --threads 2 > r2.txt 2>&1
expect r2.txt "0 12 0 0 31"
gen --threads 2
"$TNM" run job.yaml --resume > r3.txt 2>&1
expect r3.txt "0 12 0 0 31"
diff -r out/first/tiles out/job/tiles && diff -r out/first/borders out/job/borders && diff -r out/first/qa out/job/qa
echo "ok: threads change no tile or border (only config.yaml and config_hash record them)"
gen
# Every log line of per-tile work names its tile.
grep -E "samples, [0-9.]+ s" full.txt | grep -vqE "\[tile [0-9]+_[0-9]+\]" && { echo "FAIL: tile line without tile id"; exit 1; }
grep -qE "^\[info\] \[tile 1_1\] unchanged" r0.txt

# A DEM bump inside tile 1_1, more than the 40 m sampling margin from its borders.
gen --bump 470 440 35 6
"$TNM" run job.yaml --resume > dem1.txt 2>&1
expect dem1.txt "1 11 0 0 31"
grep -qE "\[tile 1_1\] [0-9]+ samples" dem1.txt
same_as_fresh

# A DEM bump on the line x = 605 between tiles 1_1 and 2_1 (away from the corners).
gen --bump 470 440 35 6 --bump 605 455 25 5
"$TNM" run job.yaml --resume > dem2.txt 2>&1
expect dem2.txt "2 10 0 1 30"
grep -qE "\[tile 2_1\] [0-9]+ samples" dem2.txt
same_as_fresh

# One network feature edited: the middle vertex of road 4, inside tile 1_1.
gen --bump 470 440 35 6 --bump 605 455 25 5 --road4 385 480
"$TNM" run job.yaml --resume > net1.txt 2>&1
expect net1.txt "1 11 0 0 31"
same_as_fresh

# A tolerance changed: every tile and border (their keep-sets) is rebuilt.
gen --bump 470 440 35 6 --bump 605 455 25 5 --road4 385 480 --tolerances 0.25,1,5
"$TNM" run job.yaml --resume > lev.txt 2>&1
expect lev.txt "12 0 0 31 0"
same_as_fresh
echo "resume checks passed"
