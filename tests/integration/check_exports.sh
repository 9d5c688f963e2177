#!/usr/bin/env bash
# check_exports.sh TNM WORK: the exports of a multi-tile store (the demo job, 5 x 2
# tiles, run into WORK/demo_exp): AOI clips watertight and on the surface, per-tile
# vertex counts, every format read back by GDAL's tools or Python, --crs, the network
# graph's counts, and the errors of bad requests.
set -euo pipefail
TNM=$1; WORK=$2; HERE=$(cd "$(dirname "$0")" && pwd)
CHECK="python3 $HERE/check_export.py"
cd "$WORK"
sed -e "s#output: [^,}]*#output: $WORK/demo_exp#" demo1.yaml > demo_exp.yaml
"$TNM" run demo_exp.yaml --threads 2 > /dev/null
S=demo_exp; E=exp_x; rm -rf $E; mkdir -p $E
"$TNM" info $S --json > $E/info.json
eps() { python3 -c "import json; print(json.load(open('$E/info.json'))['levels'][$1]['tolerance'])"; }
FINEST=$(python3 -c "import json; print(len(json.load(open('$E/info.json'))['levels']) - 1)")

# Whole finest level in every format.
"$TNM" export $S --level $FINEST --format ply -o $E/full.ply | tee $E/log.txt
"$TNM" export $S --level $FINEST --format obj -o $E/full.obj | tee -a $E/log.txt
$CHECK same_vertices $E/full.ply $E/full.obj
"$TNM" export $S --level $FINEST --format gpkg -o $E/full.gpkg | tee -a $E/log.txt
ogrinfo -so -al $E/full.gpkg > $E/ogr.txt
for l in terrain rivers lakes borders nodes bridges; do grep -q "Layer name: $l" $E/ogr.txt; done
TRI=$(python3 -c "import struct; h=open('$E/full.ply','rb').read(400).decode('latin1'); print(h.split('element face ')[1].split()[0])")
grep -A3 "Layer name: terrain" $E/ogr.txt | grep -q "Feature Count: $TRI"
VERT=$(python3 -c "h=open('$E/full.ply','rb').read(400).decode('latin1'); print(h.split('element vertex ')[1].split()[0])")
"$TNM" export $S --level $FINEST --format landxml -o $E/full.xml | tee -a $E/log.txt
$CHECK landxml $E/full.xml $VERT $TRI
"$TNM" export $S --level $FINEST --format geotiff --resolution 2000 -o $E/full.tif | tee -a $E/log.txt
gdalinfo $E/full.tif > $E/gdal.txt
grep -q 'ID\["EPSG",32613\]\]$' $E/gdal.txt
grep -q "Pixel Size = (2000.000000000000000,-2000.000000000000000)" $E/gdal.txt
grep -q "Type=Float32" $E/gdal.txt
grep -q "NoData Value=-9999" $E/gdal.txt
grep -q "COMPRESSION=DEFLATE" $E/gdal.txt
gdalinfo -json $E/full.tif > $E/gdal.json
python3 - $E/gdal.json $E/full.ply <<'PY'
import json, math, struct, sys
g = json.load(open(sys.argv[1]))
with open(sys.argv[2], "rb") as f:
    head = b""
    while not head.endswith(b"end_header\n"):
        head += f.read(1)
    nv = int(head.decode().split("element vertex ")[1].split()[0])
    data = f.read(24 * nv)
xs = [struct.unpack_from("<d", data, 24 * i)[0] for i in range(nv)]
ys = [struct.unpack_from("<d", data, 24 * i + 8)[0] for i in range(nv)]
R = 2000.0
x0, y1 = math.floor(min(xs) / R) * R, math.ceil(max(ys) / R) * R
w, h = round((math.ceil(max(xs) / R) * R - x0) / R), round((y1 - math.floor(min(ys) / R) * R) / R)
assert g["geoTransform"] == [x0, R, 0.0, y1, 0.0, -R], (g["geoTransform"], x0, y1)
assert g["size"] == [w, h], (g["size"], w, h)
print("geotiff ok: %d x %d px from (%.0f, %.0f)" % (w, h, x0, y1))
PY
"$TNM" export $S --level $FINEST --format geojson -o $E/full.geojson | tee -a $E/log.txt
ogrinfo -so -al $E/full.geojson | grep -q 'ID\["EPSG",4326\]'   # RFC 7946: WGS 84 by default
python3 -c "
import json; j=json.load(open('$E/full.geojson')); f=j['features']
assert j['type']=='FeatureCollection' and 'crs' not in j
assert all(-180<=c[0]<=180 and -90<=c[1]<=90 for x in f if x['geometry'] and x['geometry']['type']=='Point' for c in [x['geometry']['coordinates']])
print('geojson ok:', sum(x['geometry']['type']=='LineString' for x in f if x['geometry']), 'links')"

# Per-tile exports (an AOI of each tile's box) against the merged level.
python3 - "$S/manifest.json" > $E/tile_boxes.txt <<'PY'
import json, sys
m = json.load(open(sys.argv[1])); t = m["tiling"]
line = lambda v0, s, end, n, i: end if i >= n else v0 + i * s
for tile in m["tiles"]:
    c, r = tile["col"], tile["row"]
    print("%d_%d %r,%r,%r,%r" % (c, r, line(t["x0"], t["size_x"], t["x_end"], t["cols"], c),
          line(t["y0"], t["size_y"], t["y_end"], t["rows"], r), line(t["x0"], t["size_x"], t["x_end"], t["cols"], c + 1),
          line(t["y0"], t["size_y"], t["y_end"], t["rows"], r + 1)))
PY
TILES=()
while read -r name box; do
  "$TNM" export $S --level $FINEST --format ply --aoi "$box" -o $E/tile_$name.ply > /dev/null
  TILES+=($E/tile_$name.ply)
done < $E/tile_boxes.txt
$CHECK tiles $E/full.ply $S/manifest.json "${TILES[@]}"

# AOI clips across tile borders (x = 249434, 499434; y = 4848890), at two levels.
AOI="200000.5,4700000.25,600000.75,4900000.125"
for k in 1 3; do
  "$TNM" export $S --level $k --format ply -o $E/l$k.ply > /dev/null
  "$TNM" export $S --level $k --format ply --aoi $AOI -o $E/l$k-aoi.ply | tee -a $E/log.txt
  grep -q "read 6 of 9 tiles (AOI, clipped)" $E/log.txt
  $CHECK clip $E/l$k-aoi.ply $E/l$k.ply $E/full.ply ${AOI//,/ } "$(eps $k)"
done
"$TNM" export $S --level 1 --format ply --aoi $AOI --whole-triangles -o $E/l1-whole.ply | tee -a $E/log.txt
$CHECK whole $E/l1-whole.ply ${AOI//,/ }
"$TNM" export $S --level 1 --format gpkg --aoi $AOI -o $E/l1-aoi.gpkg | tee -a $E/log.txt
ogrinfo -so -al $E/l1-aoi.gpkg > $E/ogr_aoi.txt
grep -q "Layer name: rivers" $E/ogr_aoi.txt
ogrinfo -q $E/l1-aoi.gpkg -sql "SELECT COUNT(*) AS n FROM nodes WHERE kind = 'aoi'" | grep -Eq "n \(Integer\) = [1-9]"
ogrinfo -q $E/l1-aoi.gpkg -sql "SELECT COUNT(*) AS n FROM terrain" | grep -q "n (Integer) = $(python3 -c "h=open('$E/l1-aoi.ply','rb').read(400).decode('latin1'); print(h.split('element face ')[1].split()[0])")"
# A non-convex AOI polygon from a file in another CRS (lon/lat), reprojected by GDAL.
cat > $E/aoi.geojson <<'JSON'
{"type":"FeatureCollection","features":[{"type":"Feature","properties":{},"geometry":{"type":"Polygon",
 "coordinates":[[[-107.5,42.8],[-104.5,42.8],[-104.5,44.2],[-105.6,44.2],[-105.6,43.3],[-106.4,43.3],[-106.4,44.2],[-107.5,44.2],[-107.5,42.8]]]}}]}
JSON
ogr2ogr -f GPKG $E/aoi.gpkg $E/aoi.geojson
"$TNM" export $S --level 2 --format ply --aoi-file $E/aoi.gpkg -o $E/l2-file.ply | tee -a $E/log.txt
python3 "$HERE/check_watertight.py" $E/l2-file.ply 0 0 0 0 $S > /dev/null
# A lon/lat box (--aoi-crs): clipped to the curved polygon it covers in UTM, so every
# vertex maps back (gdaltransform) into the box and the clip reaches each of its edges.
BOX="-107.25,43.1,-105.4,44.05"
"$TNM" export $S --level 2 --format ply --aoi $BOX --aoi-crs EPSG:4326 -o $E/l2-4326box.ply | tee -a $E/log.txt
python3 "$HERE/check_watertight.py" $E/l2-4326box.ply 0 0 0 0 $S > /dev/null
python3 - $E/l2-4326box.ply ${BOX//,/ } <<'PY'
import struct, subprocess, sys
f = open(sys.argv[1], "rb"); head = b""
while not head.endswith(b"end_header\n"):
    head += f.readline()
nv = int(head.decode().split("element vertex ")[1].split()[0])
data = f.read(24 * nv)
xy = "".join("%.6f %.6f\n" % struct.unpack_from("<dd", data, 24 * i) for i in range(nv))
out = subprocess.run(["gdaltransform", "-s_srs", "EPSG:32613", "-t_srs", "EPSG:4326", "-output_xy"],
                     input=xy, capture_output=True, text=True, check=True).stdout.split()
lon, lat = [float(v) for v in out[0::2]], [float(v) for v in out[1::2]]
x0, y0, x1, y1 = map(float, sys.argv[2:6])
e = 1e-6
assert nv > 100 and len(lon) == nv, (nv, len(lon))
assert all(x0 - e <= a <= x1 + e and y0 - e <= b <= y1 + e for a, b in zip(lon, lat)), (min(lon), max(lon), min(lat), max(lat))
assert abs(min(lon) - x0) < 1e-4 and abs(max(lon) - x1) < 1e-4 and abs(min(lat) - y0) < 1e-4 and abs(max(lat) - y1) < 1e-4, \
    (min(lon), max(lon), min(lat), max(lat))
print("aoi-crs ok: %d vertices within the lon/lat box" % nv)
PY
grep -q "read 2 of 9 tiles (AOI, clipped)" <(tail -1 $E/log.txt)

# glb of an AOI (the 3D helper's writer fed by the clipped extract): a valid glb container
# whose terrain has the clipped vertex count.
"$TNM" export $S --level 1 --format glb --aoi $AOI -o $E/l1-aoi.glb | tee -a $E/log.txt
python3 - $E/l1-aoi.glb $E/l1-aoi.ply <<'PY'
import json, struct, sys
b = open(sys.argv[1], "rb").read()
magic, version, length = struct.unpack_from("<4sII", b, 0)
assert magic == b"glTF" and version == 2 and length == len(b), (magic, version, length)
n, kind = struct.unpack_from("<I4s", b, 12)
assert kind == b"JSON"
g = json.loads(b[20:20 + n])
mesh = next(m for m in g["meshes"] if m["name"] == "terrain")
count = g["accessors"][mesh["primitives"][0]["attributes"]["POSITION"]]["count"]
head = open(sys.argv[2], "rb").read(400).decode("latin1")
assert count == int(head.split("element vertex ")[1].split()[0]), count
print("glb ok: %d terrain vertices, meshes %s" % (count, [m["name"] for m in g["meshes"]]))
PY

# --crs: the output is in the target CRS.
"$TNM" export $S --level 1 --format gpkg --aoi $AOI --crs EPSG:4326 -o $E/l1-4326.gpkg | tee -a $E/log.txt
ogrinfo -so $E/l1-4326.gpkg terrain | grep -q 'ID\["EPSG",4326\]\]$'
ogrinfo -so $E/l1-4326.gpkg terrain | grep -Eq "Extent: \(-10[0-9]\.[0-9]+, 4[0-9]\.[0-9]+\)"
"$TNM" export $S --level 1 --format geotiff --resolution 0.02 --crs EPSG:4326 -o $E/l1-4326.tif | tee -a $E/log.txt
gdalinfo $E/l1-4326.tif | grep -q 'ID\["EPSG",4326\]\]$'
"$TNM" export $S --level 1 --format ply --crs EPSG:4326 -o $E/l1-4326.ply > /dev/null
$CHECK same_mesh $E/l1-4326.ply $E/l1.ply   # reprojected point by point: same triangles
"$TNM" export $S --level 1 --format geojson --crs EPSG:32613 -o $E/l1-utm.geojson > /dev/null
ogrinfo -so -al $E/l1-utm.geojson | grep -q 'ID\["EPSG",32613\]\]$'

# The network graph: as many nodes as distinct tile node positions, links as the store.
ogr2ogr -f CSV $E/nodes.csv $E/full.gpkg nodes -lco GEOMETRY=AS_XYZ
for f in graphml geojson; do
  "$TNM" export $S --network-graph --format $f -o $E/graph.$f | tee -a $E/log.txt
  $CHECK graph $E/graph.$f $f $E/nodes.csv $S/manifest.json
done

# Bad requests: exit 2 with the option named.
set +e
"$TNM" export $S --level 1 --format geotiff -o $E/x.tif 2>&1 | grep -q -- "--resolution"; r1=${PIPESTATUS[0]}
"$TNM" export $S --level 1 --format ply --aoi 1,2,3 -o $E/x.ply 2>&1 | grep -q -- "--aoi"; r2=${PIPESTATUS[0]}
"$TNM" export $S --level 1 --format ply --aoi 0,0,1,1 -o $E/x.ply 2>&1 | grep -q "meets no tile"; r3=${PIPESTATUS[0]}
"$TNM" export $S --level 1 --format ply --crs EPSG:999999 -o $E/x.ply 2>&1 | grep -q -- "--crs"; r4=${PIPESTATUS[0]}
"$TNM" export $S --network-graph --format ply -o $E/x.ply 2>&1 | grep -q -- "--network-graph"; r5=${PIPESTATUS[0]}
"$TNM" export $S --format tiles3d --aoi $AOI -o $E/t3 2>&1 | grep -q -- "tiles3d"; r6=${PIPESTATUS[0]}
"$TNM" export $S --level 1 --format ply --aoi-crs EPSG:4326 -o $E/x.ply 2>&1 | grep -q -- "--aoi-crs: needs --aoi"; r7=${PIPESTATUS[0]}
"$TNM" export $S --level 1 --format ply --aoi $BOX --aoi-crs EPSG:999999 -o $E/x.ply 2>&1 | grep -q -- "--aoi-crs: cannot resolve"; r8=${PIPESTATUS[0]}
set -e
[ "$r1 $r2 $r3 $r4 $r5 $r6 $r7 $r8" = "2 2 2 2 2 2 2 2" ] ||
  { echo "FAIL: bad requests exit $r1 $r2 $r3 $r4 $r5 $r6 $r7 $r8, expected 2"; exit 1; }
echo "export checks passed"
