#!/usr/bin/env bash
# Writes the small inputs and configs the CLI tests use into WORK (argument 1), with
# GDAL's command-line tools. SHARED (argument 2) is ../shared/data.
set -euo pipefail
WORK=$1; SHARED=$2
rm -rf "$WORK"; mkdir -p "$WORK"; cd "$WORK"

# A 40x30 ESRI ASCII grid (no CRS) of a tilted, bumpy surface, 0.001 degree cells.
python3 - <<'PY'
import math
rows, cols = 30, 40
with open("grid.asc", "w") as f:
    f.write(f"ncols {cols}\nnrows {rows}\nxllcorner -105.02\nyllcorner 43.0\ncellsize 0.001\nNODATA_value -9999\n")
    for r in range(rows):
        f.write(" ".join(f"{1000 + 3*c + 2*r + 5*math.sin(c/3.0)*math.cos(r/4.0):.2f}" for c in range(cols)) + "\n")
with open("nodata.asc", "w") as f:
    f.write(f"ncols 10\nnrows 10\nxllcorner -105\nyllcorner 43\ncellsize 0.001\nNODATA_value -9999\n")
    for r in range(10):
        f.write(" ".join("-9999" for c in range(10)) + "\n")
def fc(features):
    return '{"type":"FeatureCollection","features":[' + ",".join(features) + "]}"
def line(fid, coords, props='{}'):
    return '{"type":"Feature","id":%d,"properties":%s,"geometry":{"type":"LineString","coordinates":%s}}' % (fid, props, coords)
def poly(fid, coords):
    return '{"type":"Feature","id":%d,"properties":{},"geometry":{"type":"Polygon","coordinates":[%s]}}' % (fid, coords)
open("rivers.geojson", "w").write(fc([line(1, "[[-105.015,43.025],[-105.0,43.015],[-104.985,43.005]]", '{"name":"a"}')]))
open("roads.geojson", "w").write(fc([line(1, "[[-105.015,43.005],[-104.985,43.025]]")]))
open("lakes.geojson", "w").write(fc([poly(1, "[[-104.99,43.02],[-104.986,43.02],[-104.986,43.024],[-104.99,43.024],[-104.99,43.02]]")]))
open("unclosed_lake.geojson", "w").write(fc([line(7, "[[-104.99,43.02],[-104.986,43.02],[-104.986,43.024]]")]))
open("zero_length.geojson", "w").write(fc([line(5, "[[-105.0,43.01],[-105.0,43.01]]")]))
open("self_intersecting.geojson", "w").write(fc([line(9, "[[-105.01,43.01],[-104.99,43.02],[-104.99,43.01],[-105.01,43.02]]")]))
open("returning_line.geojson", "w").write(fc([line(4, "[[-105.01,43.01],[-104.99,43.02],[-105.01,43.01]]")]))
PY
gdal_translate -q -a_srs EPSG:4326 -of GTiff grid.asc grid.tif
gdal_translate -q -of GTiff grid.asc nocrs.tif
gdal_translate -q -a_srs EPSG:4326 -of GTiff nodata.asc nodata.tif
rm -f grid.asc.aux.xml nocrs.tif.aux.xml

config() {  # config NAME TERRAIN NETWORKS_YAML [EXTRA]
  cat > "$1.yaml" <<YAML
job: {name: $1, output: out/$1}
crs: auto
terrain: [{path: $2}]
networks:
$3
levels: {tolerances: [0.5, 2, 8]}
rules: {snap: 1${5:-}}
outputs: [{format: gpkg, level: 0}, {format: ply, level: 3}]
${4:-}
YAML
}
NETS='  - {name: rivers, path: rivers.geojson, class: river, z: sample}
  - {name: roads, path: roads.geojson, class: road, z: sample}
  - {name: lakes, path: lakes.geojson, class: lake, z: sample}'
config good grid.tif "$NETS" "" ", bridges: [[road, river]]"
config nocrs nocrs.tif "$NETS"
config nodata nodata.tif "$NETS"
config nodata_only nodata.tif ""
config missing_file missing.tif "$NETS"
config missing_layer grid.tif '  - {name: rivers, path: rivers.geojson, layer: nope, class: river}'
config unclosed_lake grid.tif '  - {name: lakes, path: unclosed_lake.geojson, class: lake}'
config zero_length grid.tif '  - {name: rivers, path: zero_length.geojson, class: river}'
config self_intersecting grid.tif '  - {name: rivers, path: self_intersecting.geojson, class: river}'
config returning_line grid.tif '  - {name: roads, path: returning_line.geojson, class: road}'
config unknown_key grid.tif "$NETS" 'colour: blue'
# The demo, with its output here instead of the source tree, twice for determinism.
for n in 1 2; do
  sed -e "s#output: [^,}]*#output: $WORK/demo$n#" -e "s#\.\./\.\./shared/data#$SHARED#g" \
    "$(dirname "$0")/../../configs/demo.yaml" > demo$n.yaml 2>/dev/null || true
done
echo "inputs written to $WORK"
