#!/usr/bin/env bash
# check_border_networks.sh TNM WORK: networks lying along a tile border. A river runs
# exactly along a vertical tile border and a road crosses it between two of the river's
# vertices (a bridge on the border). The border point there must take the river's
# height, as a tile's own vertex would (construct/topology.hpp, height_network): the
# river stays downhill, the deck stays above the water, and `tnm qa` passes.
set -euo pipefail
TNM=$1; WORK=$2
HERE=$(cd "$(dirname "$0")" && pwd)
rm -rf "$WORK"; mkdir -p "$WORK"; cd "$WORK"
# run_qa_export NAME: runs NAME.yaml into out/NAME, requires `tnm qa` to pass and
# exports the finest level to NAME.gpkg.
run_qa_export() {
  "$TNM" run "$1.yaml" > "$1.txt"
  "$TNM" qa "out/$1" -o "qa_$1" --no-render | tee "qa_$1.txt"
  head -1 "qa_$1.txt" | grep -qx "PASS"
  local finest
  finest=$(python3 -c "import json; print(len(json.load(open('out/$1/manifest.json'))['levels']) - 1)")
  "$TNM" export "out/$1" --level "$finest" --format gpkg -o "$1.gpkg" > /dev/null
}
python3 "$HERE/synthetic_job.py" . --tile-size 300 --threads 2 --output out/first > /dev/null
gdal_translate -q -a_srs EPSG:32633 -of GTiff dem.asc dem.tif
"$TNM" run job.yaml > first.txt
# The tiling's first vertical border, from the first run's manifest.
read -r X Y0 < <(python3 -c "
import json; t = json.load(open('out/first/manifest.json'))['tiling']
print(repr(t['x0'] + t['size_x']), repr(t['y0']))")
PYTHONPATH="$HERE" python3 - "$X" "$Y0" <<'PY'
import json, sys
X, Y0 = float(sys.argv[1]), float(sys.argv[2])
from geojson_util import lines_fc as fc, CRS
river = [[X, Y0 + 40 + 20 * k] for k in range(0, 40)]       # along the border, a vertex every 20 m
roads = [[[X - 160, Y0 + 297], [X + 160, Y0 + 311]],          # crosses it at y0 + 304 (no river vertex)
         [[X - 120, Y0 + 533.3], [X + 140, Y0 + 527.1]]]
json.dump(fc([river]), open("rivers.geojson", "w"))
json.dump(fc(roads), open("roads.geojson", "w"))
PY
sed -i 's#output: out/first#output: out/job#' job.yaml
"$TNM" run job.yaml > run.txt
"$TNM" qa out/job -o qa --no-render | tee qa.txt
FINEST=$(python3 -c "import json; print(len(json.load(open('out/job/manifest.json'))['levels']) - 1)")
"$TNM" export out/job --level "$FINEST" --format gpkg -o finest.gpkg > /dev/null
python3 - "$X" <<'PY'
import json, sys, subprocess
X = float(sys.argv[1])
r = json.load(open("qa/report.json"))
hy = r["hydrology"]
assert r["status"] == "PASS", r["status_line"]
assert hy["bridges"]["count"] >= 2, hy["bridges"]
# Every bridge on the border: its water is the river's interpolation between the
# river's vertices either side (the river's own height), not the road's.
def layer(name):
    return json.loads(subprocess.run(["ogr2ogr", "-f", "GeoJSON", "/vsistdout/", "finest.gpkg", name],
                                     capture_output=True, text=True, check=True).stdout)["features"]
river = sorted({tuple(p) for f in layer("rivers") for p in f["geometry"]["coordinates"] if p[0] == X},
               key=lambda p: p[1])
bridges = [(f["geometry"]["coordinates"][0], f["geometry"]["coordinates"][1], f["properties"]["water_z"])
           for f in layer("bridges") if f["geometry"]["coordinates"][0] == X]
assert len(bridges) >= 2, bridges
for bx, by, bz in bridges:
    below = max((p for p in river if p[1] < by), key=lambda p: p[1])
    above = min((p for p in river if p[1] > by), key=lambda p: p[1])
    t = (by - below[1]) / (above[1] - below[1])
    water = below[2] + t * (above[2] - below[2])
    assert min(below[2], above[2]) - 1e-6 <= bz <= max(below[2], above[2]) + 1e-6, (bz, below, above)
    print("bridge at y %.3f: water %.4f m between %.4f and %.4f (interpolated %.4f)" % (by, bz, below[2], above[2], water))
deck_ok = all(b["clearance"] >= 0 for b in hy["bridges"]["list"])
assert deck_ok, hy["bridges"]["list"]
print("border networks ok:", r["status_line"])
PY

# With snap 0 the border's posts on the river stay, as vertices of the river at its
# height: the river is still downhill.
sed -e 's#snap: 2#snap: 0#' -e 's#output: out/job#output: out/snap0#' job.yaml > snap0.yaml
grep -q "snap: 0" snap0.yaml
"$TNM" run snap0.yaml > snap0.txt
"$TNM" qa out/snap0 -o qa_snap0 --no-render | tee qa_snap0.txt
head -1 qa_snap0.txt | grep -qx "PASS"

# A lake whose shores lie on a vertical and a horizontal border (a corner on the grid
# corner), a river through it crossing the shore on the border, a road over both, and a
# second lake west of the border: flat lakes and a downhill river with snap 2 and 0.
read -r XC YC < <(python3 -c "
import json; t = json.load(open('out/first/manifest.json'))['tiling']
print(repr(t['x0'] + t['size_x']), repr(t['y0'] + t['size_y']))")
PYTHONPATH="$HERE" python3 - "$XC" "$YC" <<'PY'
import json, sys
X, Y = float(sys.argv[1]), float(sys.argv[2])
from geojson_util import geoms_fc as fc, CRS
lakes = [[[X, Y], [X + 120, Y], [X + 120, Y + 90], [X, Y + 90], [X, Y]],
         [[X - 100, Y - 200], [X, Y - 200], [X, Y - 120], [X - 100, Y - 120], [X - 100, Y - 200]]]
json.dump(fc([{"type": "Polygon", "coordinates": [r]} for r in lakes]), open("lakes.geojson", "w"))
json.dump(fc([{"type": "LineString", "coordinates": [[X + 60, Y + 250], [X + 60, Y + 91], [X + 60, Y + 45],
                                                      [X + 60, Y - 150]]}]), open("rivers.geojson", "w"))
json.dump(fc([{"type": "LineString", "coordinates": [[X - 150, Y + 40], [X + 200, Y + 47]]}]),
          open("roads.geojson", "w"))
PY
for snap in 2 0; do
  sed -e "s#snap: 2#snap: $snap#" -e "s#output: out/job#output: out/lake$snap#" job.yaml > lake$snap.yaml
  "$TNM" run lake$snap.yaml > lake$snap.txt
  "$TNM" qa out/lake$snap -o qa_lake$snap --no-render | tee qa_lake$snap.txt
  head -1 qa_lake$snap.txt | grep -qx "PASS"
  python3 -c "
import json; h = json.load(open('qa_lake$snap/report.json'))['hydrology']
assert h['lakes']['links'] >= 2 and h['lakes']['not_flat'] == 0 and h['bridges']['count'] >= 1, h
print('lakes on the borders, snap $snap: flat,', h['bridges']['count'], 'bridge(s)')"
done

# A lake over a grid corner, straddling both borders, with a river through the corner
# (its two vertices outside the lake): inside the lake every vertex of the finest level
# is at the lake's level, the border's crossings of the strip's edges and the river's
# cut at the corner included (they used to interpolate between the level and the
# ground, and the river dipped at the corner and rose out of it).
PYTHONPATH="$HERE" python3 - "$XC" "$YC" <<'PY'
import json, sys
X, Y = float(sys.argv[1]), float(sys.argv[2])
from geojson_util import geoms_fc as fc, CRS
ring = [[X - 73, Y - 47], [X + 67, Y - 47], [X + 67, Y + 53], [X - 73, Y + 53], [X - 73, Y - 47]]
json.dump(fc([{"type": "Polygon", "coordinates": [ring]}]), open("lakes.geojson", "w"))
json.dump(fc([{"type": "LineString", "coordinates": [[X - 150, Y + 150], [X + 150, Y - 150]]}]),
          open("rivers.geojson", "w"))
json.dump(fc([{"type": "LineString", "coordinates": [[X - 150, Y - 160], [X + 150, Y - 170]]}]),
          open("roads.geojson", "w"))
PY
sed -e "s#output: out/job#output: out/corner#" job.yaml > corner.yaml
"$TNM" run corner.yaml > corner.txt
FINEST=$(python3 -c "import json; print(len(json.load(open('out/corner/manifest.json'))['levels']) - 1)")
for level in 0 "$FINEST"; do
  "$TNM" export out/corner --level "$level" --format obj -o corner$level.obj > /dev/null
  python3 - "$XC" "$YC" corner$level.obj <<'PY'
import sys
X, Y = float(sys.argv[1]), float(sys.argv[2])
zs = []
for line in open(sys.argv[3]):
    if line.startswith("v "):
        x, y, z = map(float, line.split()[1:4])
        if X - 73 + 1e-6 < x < X + 67 - 1e-6 and Y - 47 + 1e-6 < y < Y + 53 - 1e-6:
            zs.append((z, x, y))
assert zs, "no vertex inside the lake"
levels = {z for z, _, _ in zs}
assert len(levels) == 1, sorted(zs)[:3] + sorted(zs)[-3:]
print("%s: %d vertices inside the lake over the corner, all at %.4f m" % (sys.argv[3], len(zs), zs[0][0]))
PY
done
"$TNM" qa out/corner -o qa_corner --no-render | tee qa_corner.txt
head -1 qa_corner.txt | grep -qx "PASS"

# A tributary joining a lower river just before it crosses a tile border: the junction
# (between the vertices of both rivers) is made in the pre-pass, so the river fix on
# whole features lowers the tributary below it, and its border crossing takes the
# lowered height (it was interpolated between the tributary's own vertices and pinned:
# the tributary ran from the junction uphill into the border). Heights given (z:
# geometry) so the conflict does not depend on the terrain.
PYTHONPATH="$HERE" python3 - "$XC" "$YC" <<'PY'
import json, sys
X, Y = float(sys.argv[1]), float(sys.argv[2])
from geojson_util import lines_fc as fc, CRS
main = [[X - 140, Y + 40, 100.0], [X + 120, Y + 40, 90.0]]     # west to east, above the border y = Y
trib = [[X - 55, Y + 180, 200.0], [X - 55, Y - 150, 150.0]]    # north to south, crosses main at Y + 40, then the border
json.dump(fc([main, trib]), open("rivers.geojson", "w"))
json.dump(fc([[[X + 200, Y - 140], [X + 260, Y - 120]]]), open("roads.geojson", "w"))
json.dump({"type": "FeatureCollection", "crs": CRS, "features": []}, open("lakes.geojson", "w"))
PY
sed -e "s#output: out/job#output: out/junction#" -e "s#name: rivers, path: rivers.geojson, class: river, z: sample#name: rivers, path: rivers.geojson, class: river, z: geometry#" \
  job.yaml > junction.yaml
grep -q "z: geometry" junction.yaml
run_qa_export junction
python3 - "$XC" "$YC" <<'PY'
import json, subprocess, sys
X, Y = float(sys.argv[1]), float(sys.argv[2])
feats = json.loads(subprocess.run(["ogr2ogr", "-f", "GeoJSON", "/vsistdout/", "junction.gpkg", "rivers"],
                                  capture_output=True, text=True, check=True).stdout)["features"]
# The tributary's vertices from north to south (its links, any tile): never rising.
pts = sorted({tuple(p) for f in feats if f["properties"]["feature"] == 2 for p in f["geometry"]["coordinates"]},
             key=lambda p: -p[1])
assert len(pts) >= 4, pts
for a, b in zip(pts, pts[1:]):
    assert b[2] <= a[2] + 1e-6, ("uphill", a, b)
border = [p for p in pts if p[1] == Y]
junction = 100.0 + (90.0 - 100.0) * ((X - 55) - (X - 140)) / 260.0  # the main river's height there
assert border and border[0][2] <= junction + 1e-6, (border, junction)
print("tributary downhill through the junction and the border:", ["%.2f" % p[2] for p in pts])
PY

# A river crossing a border, then a lake's shore between its own vertices, with the
# lake's level above the river's straight profile there: the pre-pass inserts the
# shore crossing (pinned at the level, as a tile's triangulation makes it), so the
# river fix on whole features keeps the border crossing above the level (it was
# interpolated below it and pinned, and the river rose from the border into the lake).
PYTHONPATH="$HERE" python3 - "$XC" "$YC" <<'PY'
import json, sys
X, Y = float(sys.argv[1]), float(sys.argv[2])
from geojson_util import geoms_fc, lines_fc, CRS
ring = [[X + 110, Y - 60, 180.0], [X + 110, Y - 140, 180.0], [X + 190, Y - 140, 180.0], [X + 190, Y - 60, 180.0],
        [X + 110, Y - 60, 180.0]]
json.dump(geoms_fc([{"type": "Polygon", "coordinates": [ring]}]), open("lakes.geojson", "w"))
json.dump(lines_fc([[[X + 150, Y + 250, 200.0], [X + 150, Y - 250, 100.0]]]), open("rivers.geojson", "w"))
json.dump(lines_fc([[[X + 200, Y - 240], [X + 260, Y - 220]]]), open("roads.geojson", "w"))
PY
sed -e "s#output: out/job#output: out/shore#" \
  -e "s#name: rivers, path: rivers.geojson, class: river, z: sample#name: rivers, path: rivers.geojson, class: river, z: geometry#" \
  -e "s#name: lakes, path: lakes.geojson, class: lake, z: sample#name: lakes, path: lakes.geojson, class: lake, z: geometry#" \
  job.yaml > shore.yaml
test "$(grep -c "z: geometry" shore.yaml)" = 2
run_qa_export shore
python3 - "$XC" "$YC" <<'PY'
import json, subprocess, sys
X, Y = float(sys.argv[1]), float(sys.argv[2])
feats = json.loads(subprocess.run(["ogr2ogr", "-f", "GeoJSON", "/vsistdout/", "shore.gpkg", "rivers"],
                                  capture_output=True, text=True, check=True).stdout)["features"]
pts = sorted({tuple(p) for f in feats for p in f["geometry"]["coordinates"]}, key=lambda p: -p[1])
for a, b in zip(pts, pts[1:]):
    assert b[2] <= a[2] + 1e-6, ("uphill", a, b)
at = {p[1]: p[2] for p in pts}
assert Y in at and at[Y] >= 180.0 - 1e-6, (Y, at.get(Y))         # the border crossing, above the level
assert abs(at.get(Y - 60, 0) - 180.0) < 1e-6, at.get(Y - 60)        # the shore crossing, at the level
print("river downhill from the border into the lake:", ["%.2f" % p[2] for p in pts])
PY

# Two rivers crossing exactly at a grid corner (slopes -1/2 and 1): their junction,
# computed in the pre-pass, came a rounding away from the corner, and the tiles around
# it disagreed about the vertex there (border_match). Network points within 1e-9 of a
# tile of a grid line are now moved onto it.
PYTHONPATH="$HERE" python3 - "$XC" "$YC" <<'PY'
import json, sys
X, Y = float(sys.argv[1]), float(sys.argv[2])
from geojson_util import lines_fc as fc, CRS
# Offsets found to put the computed crossing 1.2e-10 east of the corner (X, Y) = (500305, 5000305).
a1, a2, c1, c2 = 137.596, 84.905, 65.185, 75.685
json.dump(fc([[[X - a1, Y + a1 * 0.5], [X + a2, Y - a2 * 0.5]], [[X - c1, Y - c1 * 3], [X + c2, Y + c2 * 3]]]),
          open("rivers.geojson", "w"))
json.dump(fc([[[X + 200, Y - 140], [X + 260, Y - 120]]]), open("roads.geojson", "w"))
json.dump({"type": "FeatureCollection", "crs": CRS, "features": []}, open("lakes.geojson", "w"))
PY
sed -e "s#output: out/job#output: out/cross#" job.yaml > cross.yaml
"$TNM" run cross.yaml > cross.txt
"$TNM" qa out/cross -o qa_cross --no-render | tee qa_cross.txt
head -1 qa_cross.txt | grep -qx "PASS"
