#!/usr/bin/env bash
# check_tiled.sh TNM WORK: tiled jobs on a synthetic projected DEM (EPSG:32633, 121 x 91
# posts of 10 m) with a river and roads that cross borders, one along a grid line and
# one through a grid corner, and a lake across a border. Checks, for 2x2 and 4x3 tiles:
# every level merges watertight; max error <= tolerance; byte-identical tiles and
# manifest for --threads 1 and 2 and for shards 1/2 + 2/2 + --finalize (vetoed border
# removals included) and for tiles that keep their build after their own vetoes vs built
# again, and for tiles built again from their first-level checkpoint vs every level built;
# border keep-sets applied (fewer border vertices at level 0).
set -euo pipefail
TNM=$1; WORK=$2; HERE=$(cd "$(dirname "$0")" && pwd)
# Vetoes are what the rounds, the kept builds and the shards' finalize are tested on,
# and this small job has few: the forced removals here clip ears only (no search of the
# star's other triangulations, which saves most vetoes), as before session 11.
export TNM_TEST_EARS_ONLY=1
rm -rf "$WORK"; mkdir -p "$WORK"; cd "$WORK"
python3 - <<'PY'
import math
cols, rows = 121, 91
with open("dem.asc", "w") as f:
    f.write(f"ncols {cols}\nnrows {rows}\nxllcorner 500000\nyllcorner 5000000\ncellsize 10\nNODATA_value -9999\n")
    for r in range(rows):
        y = (rows - 1 - r) * 10.0
        f.write(" ".join("%.3f" % (200 + 0.05 * x - 0.03 * y + 8 * math.sin(x / 70.0) * math.cos(y / 55.0)
                                   + 3 * math.sin(x / 17.0 + y / 23.0))
                         for x in (c * 10.0 for c in range(cols))) + "\n")
CRS = '"crs":{"type":"name","properties":{"name":"urn:ogc:def:crs:EPSG::32633"}}'
def fc(feats):
    return '{"type":"FeatureCollection",%s,"features":[%s]}' % (CRS, ",".join(feats))
def line(fid, pts):
    return '{"type":"Feature","id":%d,"properties":{"name":"f%d"},"geometry":{"type":"LineString","coordinates":%s}}' % (
        fid, fid, [[500000 + x, 5000000 + y] for x, y in pts])
def poly(fid, pts):
    return '{"type":"Feature","id":%d,"properties":{},"geometry":{"type":"Polygon","coordinates":[%s]}}' % (
        fid, [[500000 + x, 5000000 + y] for x, y in pts + pts[:1]])
open("rivers.geojson", "w").write(fc([
    line(1, [(40, 860), (260, 700), (420, 520), (640, 430), (900, 250), (1160, 60)]),
    line(2, [(605, 880), (605, 640), (605, 400), (640, 430)]),        # along the grid line x = 605
]))
open("roads.geojson", "w").write(fc([
    line(1, [(30, 60), (400, 320), (800, 610), (1180, 880)]),
    line(2, [(205, 205), (305, 305), (405, 405)]),                   # through the corner (305, 305)
    line(3, [(880, 80), (920, 300), (880, 500), (920, 700), (880, 860)]),  # zig-zag across x = 905
]))
open("lakes.geojson", "w").write(fc([poly(1, [(830, 560), (990, 560), (990, 680), (830, 680)])]))
PY
gdal_translate -q -a_srs EPSG:32633 -of GTiff dem.asc dem.tif
job() {  # job NAME TILE_SIZE
  cat > "$1.yaml" <<YAML
job: {name: $1, output: out/$1, threads: 1}
crs: auto
terrain: [{path: dem.tif}]
networks:
  - {name: rivers, path: rivers.geojson, class: river, z: sample}
  - {name: roads, path: roads.geojson, class: road, z: sample}
  - {name: lakes, path: lakes.geojson, class: lake, z: sample}
tiling: {tile_size: $2, halo: 30}
levels: {tolerances: [0.25, 1, 4]}
rules: {snap: 2, bridges: [[road, river]]}
YAML
}
BOX="500005 5000005 501205 5000905"   # the outer posts
for t in 600 300; do
  job t$t $t
  "$TNM" plan t$t.yaml
  "$TNM" run t$t.yaml --threads 1 --progress none > run1.txt 2> quiet.txt
  if grep -q "^progress" quiet.txt; then echo "--progress none printed progress"; exit 1; fi
  # Tiles keep the raster's post grid: construction splits plain cells directly (the
  # raster route) instead of inserting every post into CGAL.
  rm -rf out/t$t.route
  sed "s#output: out/t$t#output: out/t$t.route#" t$t.yaml > route.yaml
  "$TNM" --log-level debug run route.yaml --progress none > /dev/null 2> route.txt
  tiles=$(grep -c "samples, .* s" route.txt || true)
  routed=$(grep -c "construct: raster route, [0-9]* of [0-9]* cells plain" route.txt || true)
  if [[ "$tiles" -eq 0 || "$routed" -lt "$tiles" ]]; then echo "raster route in $routed of $tiles tile builds"; exit 1; fi
  rm -rf out/t$t.route
  cp -r out/t$t out/t$t.threads1
  rm -rf out/t$t
  "$TNM" run t$t.yaml --threads 2 --progress plain > run2.txt 2> progress.txt
  grep -q "progress 100%  tiles [0-9]*/[0-9]*, .* cells/s" progress.txt   # GDAL-style 0..1 progress, tiles and cells/s
  cat run2.txt
  diff -r out/t$t.threads1 out/t$t            # byte-identical for 1 and 2 threads
  sed -n 's/.*(\([0-9]*\) keep their build).*/\1/p' quiet.txt >> adopted.txt
  grep -c "first level from its checkpoint" quiet.txt >> resumed.txt || true
  rm -rf out/t$t
  TNM_TEST_NO_ADOPT=1 "$TNM" run t$t.yaml --threads 2 --progress none > /dev/null 2>&1
  diff -r out/t$t.threads1 out/t$t            # a tile keeping its build == building it again
  rm -rf out/t$t
  TNM_TEST_NO_ADOPT=1 TNM_TEST_NO_CHECKPOINT=1 "$TNM" run t$t.yaml --threads 2 --progress none > /dev/null 2>&1
  diff -r out/t$t.threads1 out/t$t            # ... and == building every level again
  rm -rf out/t$t
  # Second-round tiles built ahead of their borders (one thread, whenever one can be),
  # then taken or dropped: the same store.
  TNM_TEST_AHEAD_FIRST=1 "$TNM" --log-level debug run t$t.yaml --threads 1 --progress none > /dev/null 2> ahead.txt
  diff -r out/t$t.threads1 out/t$t
  echo "$(grep -c 'built ahead of its borders in' ahead.txt) $(grep -c 'samples, built ahead' ahead.txt)" >> ahead_counts.txt
  rm -rf out/t$t
  "$TNM" run t$t.yaml --shard 2/2 > /dev/null
  "$TNM" run t$t.yaml --shard 1/2 > /dev/null
  # A shard's tile changed after it was written (same size): --finalize refuses it
  # (no vetoes: the shards' tiles are final), or builds it again (vetoes: tile rounds).
  tile=$(ls out/t$t/tiles/*.tnt | head -1)
  cp "$tile" tile.bak
  python3 -c "import sys; p=sys.argv[1]; b=bytearray(open(p,'rb').read()); b[len(b)//2]^=1; open(p,'wb').write(b)" "$tile"
  rc=0; "$TNM" run t$t.yaml --finalize > /dev/null 2> finalize.txt || rc=$?
  if [[ $rc -eq 0 ]]; then
    diff -r -x 'manifest.shard-*' out/t$t.threads1 out/t$t
  elif [[ $rc -ne 1 ]] || ! grep -q "changed since it was written (checksum mismatch)" finalize.txt; then
    echo "--finalize over a changed tile: exit $rc"; cat finalize.txt; exit 1
  fi
  mv tile.bak "$tile"
  "$TNM" run t$t.yaml --finalize > /dev/null
  rm -f out/t$t/manifest.shard-*
  diff -r out/t$t.threads1 out/t$t            # shards + finalize == one run
  "$TNM" info out/t$t --json > info.json
  python3 -c "import json; m=json.load(open('info.json')); \
    bad=[l for l in m['levels'] if l['max_error'] > l['tolerance'] + 1e-6]; \
    print('levels', len(m['levels']), 'tiles', len(m['tiles'])); assert not bad, bad"
  for k in 0 1 2 3; do
    "$TNM" export out/t$t --level $k --format ply -o exp/t$t-l$k.ply > /dev/null
    python3 "$HERE/check_watertight.py" exp/t$t-l$k.ply $BOX
  done
  python3 "$HERE/check_border_keepsets.py" out/t$t exp/t$t-l3.ply exp/t$t-l0.ply
done
# Shards whose tiles are final (a tilted plane without networks: no border removal is
# vetoed): --finalize only sums them, after checking every tile's checksum.
python3 -c "
print('ncols 61\nnrows 41\nxllcorner 500000\nyllcorner 5000000\ncellsize 10\nNODATA_value -9999')
for r in range(41): print(' '.join('%.3f' % (100 + 0.5 * c + 0.25 * r) for c in range(61)))" > plane.asc
gdal_translate -q -a_srs EPSG:32633 -of GTiff plane.asc plane.tif
cat > whole.yaml <<YAML
job: {name: whole, output: out/whole, threads: 1}
crs: auto
terrain: [{path: plane.tif}]
tiling: {tile_size: 200, halo: 30}
levels: {tolerances: [0.25, 1, 4]}
YAML
"$TNM" run whole.yaml --progress none > /dev/null 2>&1
cp -r out/whole out/whole.one
rm -rf out/whole
"$TNM" run whole.yaml --shard 1/2 > /dev/null 2>&1
"$TNM" run whole.yaml --shard 2/2 > /dev/null 2>&1
tile=$(ls out/whole/tiles/*.tnt | head -1)
cp "$tile" tile.bak
python3 -c "import sys; p=sys.argv[1]; b=bytearray(open(p,'rb').read()); b[len(b)//2]^=1; open(p,'wb').write(b)" "$tile"
rc=0; "$TNM" run whole.yaml --finalize > /dev/null 2> finalize.txt || rc=$?
if [[ $rc -ne 1 ]] || ! grep -q "tiles/.*changed since it was written (checksum mismatch)" finalize.txt; then
  echo "--finalize over a changed tile of a shard without vetoes: exit $rc"; cat finalize.txt; exit 1
fi
mv tile.bak "$tile"
"$TNM" run whole.yaml --finalize > finalize.txt 2>&1
if grep -q "tiles to evaluate again" finalize.txt; then echo "the no-veto job vetoed"; exit 1; fi
rm -f out/whole/manifest.shard-*
diff -r out/whole.one out/whole
# Some tile vetoed only points of its own (their build was kept, not repeated).
awk '{s += $1} END {if (s == 0) {print "no tile kept its build after its own vetoes"; exit 1}}' adopted.txt
# Tiles were built ahead, and some of those builds taken.
awk '{b += $1; t += $2} END {print "built ahead", b, "taken", t; if (b == 0 || t == 0) exit 1}' ahead_counts.txt
# Some tile built again took its first level from its checkpoint (the diffs above: the
# same store as building every level), and no checkpoint outlives its job.
awk '{s += $1} END {if (s == 0) {print "no tile resumed from its first-level checkpoint"; exit 1}}' resumed.txt
echo "tiled checks passed"
