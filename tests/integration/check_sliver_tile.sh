#!/usr/bin/env bash
# check_sliver_tile.sh TNM WORK DATA: the PRISM DEM (geographic) in 50 km UTM tiles.
# The tiling's top row cuts the curved edge of the DEM's footprint so that tile 1_8
# holds only the points of the border it shares with the tile below, all on one line:
# such a tile has no data (it used to fail the run, exit 3, "fewer than 3 of them
# non-collinear"); the run succeeds, the store is watertight and `tnm qa` passes.
set -euo pipefail
TNM=$1; WORK=$2; DATA=$3
rm -rf "$WORK"; mkdir -p "$WORK"; cd "$WORK"
cat > sliver.yaml <<YAML
job: {name: sliver, output: out}
crs: auto
terrain: [{path: $DATA/rockies_north_prism_dem.tif}]
tiling: {tile_size: 50000, halo: 10000}
levels: {tolerances: [10, 25, 50, 100]}
YAML
"$TNM" --log-level info run sliver.yaml --threads 2 --progress none > run.txt 2> log.txt
grep -q "\[tile 1_8\] [0-9]* samples, .* (no data)" log.txt
grep "without data" run.txt
"$TNM" qa out -o qa --no-render | tee qa.txt
head -1 qa.txt | grep -qx "PASS"
