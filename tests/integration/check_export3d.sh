#!/usr/bin/env bash
# check_export3d.sh MODE TNM WORK NPM_DIR SHARED: the glb and 3D Tiles exports of the
# demo store (configs/demo.yaml, built by MODE "store" into WORK/demo).
#   store   build the store
#   glb     glb exports (ECEF, --local, --networks) and the tileset: the Khronos glTF
#           validator reports no error on any glb; counts match the PLY export; the
#           tileset's tree, errors and files; usage errors; DIR replaced, not mixed
#   cesium  the tileset in CesiumJS in headless Chromium (tests/browser): every
#           content loaded, no error, terrain heights where the DEM has them, and a
#           screenshot that is not blank
set -euo pipefail
MODE=$1; TNM=$2; WORK=$3; NPM=$4; SHARED=$5
HERE=$(cd "$(dirname "$0")" && pwd)
BROWSER=$HERE/../browser
mkdir -p "$WORK"; cd "$WORK"
need() { command -v "$1" >/dev/null 2>&1 || { echo "FAIL: $1 not found (scripts/install-deps.sh installs it)"; exit 1; }; }

case $MODE in
store)
  sed -e "s#output: [^,}]*#output: $WORK/demo#" -e "s#\.\./\.\./shared/data#$SHARED#g" \
    "$HERE/../../configs/demo.yaml" > demo.yaml
  rm -rf demo
  "$TNM" run demo.yaml --progress none > run.txt
  grep -q "store written to" run.txt
  ;;

glb)
  need node
  rm -rf glb tiles tiles.tmp-* notatileset
  mkdir -p glb
  s=$(date +%s%N)
  "$TNM" export demo --level 4 --format glb -o glb/l4.glb
  echo "glb finest level: $(stat -c %s glb/l4.glb) bytes in $(( ($(date +%s%N) - s) / 1000000 )) ms"
  "$TNM" export demo --level 0 --format glb -o glb/l0.glb
  "$TNM" export demo --tolerance 30 --format glb --networks rivers -o glb/t30_rivers.glb
  "$TNM" export demo --level 4 --format glb --local -o glb/l4_local.glb
  "$TNM" export demo --level 4 --format ply -o glb/l4.ply
  "$TNM" export demo --format tiles3d -o tiles
  "$TNM" export demo --format tiles3d -o tiles | tee tiles3d.txt   # again: replaces the previous tileset
  "$TNM" info demo --json > info.json
  # Usage errors exit 2 and write nothing.
  mkdir -p notatileset && echo keep > notatileset/keep.txt
  for args in "--format tiles3d -o notatileset" "--format tiles3d --level 1 -o t2" "--level 1 --format ply --local -o x.ply" \
              "--level 1 --format glb --networks canals -o x.glb"; do
    set +e; "$TNM" export demo $args > err.txt 2>&1; rc=$?; set -e
    [ $rc -eq 2 ] || { echo "FAIL: tnm export demo $args exited $rc, expected 2"; cat err.txt; exit 1; }
  done
  test -f notatileset/keep.txt && ! test -e notatileset/tileset.json && ! test -e t2 && ! test -e x.glb
  ! ls -d tiles.tmp-* 2>/dev/null
  node "$BROWSER/validate_glb.js" "$NPM/node_modules" glb tiles | tee validate.txt
  python3 - <<'PY'
import json, os, struct
def glb_json(path):
    with open(path, 'rb') as f:
        magic, version, length = struct.unpack('<4sII', f.read(12))
        assert magic == b'glTF' and version == 2 and length == os.path.getsize(path), path
        n, kind = struct.unpack('<II', f.read(8))
        assert kind == 0x4E4F534A, path
        return json.loads(f.read(n))
def terrain_counts(path):
    g = glb_json(path)
    mesh = next(m for m in g['meshes'] if m['name'] == 'terrain')
    p = mesh['primitives'][0]
    return g['accessors'][p['attributes']['POSITION']]['count'], g['accessors'][p['indices']]['count'] // 3, g
# The glb holds the same welded surface as the PLY export.
with open('glb/l4.ply', 'rb') as f:
    head = f.read(400).split(b'end_header')[0].decode()
ply_v = int(head.split('element vertex ')[1].split()[0]); ply_f = int(head.split('element face ')[1].split()[0])
v, t, g = terrain_counts('glb/l4.glb')
assert (v, t) == (ply_v, ply_f), ((v, t), (ply_v, ply_f))
names = sorted(m['name'] for m in g['meshes'])
assert names == ['borders', 'lakes', 'rivers', 'terrain'], names
assert sorted(m['name'] for m in glb_json('glb/t30_rivers.glb')['meshes']) == ['rivers', 'terrain']
assert terrain_counts('glb/l4_local.glb')[:2] == (v, t)
tr = next(n for n in g['nodes'] if n['name'] == 'tnm')['translation']
r = (tr[0]**2 + tr[1]**2 + tr[2]**2) ** 0.5
assert 6.35e6 < r < 6.40e6, r              # ECEF: near the earth's surface
tl = next(n for n in glb_json('glb/l4_local.glb')['nodes'] if n['name'] == 'tnm')['translation']
assert 1e5 < tl[0] < 1.5e6 and 4e6 < -tl[2] < 6e6, tl   # UTM easting, northing (glTF z = -northing)
# The tileset: a chain per tile, coarsest to finest, errors = the manifest's.
m = json.load(open('info.json'))
errors = [l['tolerance'] for l in sorted(m['levels'], key=lambda l: l['level'])]
ts = json.load(open('tiles/tileset.json'))
assert ts['asset']['version'] == '1.1'
root = ts['root']
assert 'content' not in root and root['refine'] == 'REPLACE' and root['geometricError'] >= 2 * errors[0]
assert len(root['children']) == len(m['tiles']), (len(root['children']), len(m['tiles']))
uris = []
for node in root['children']:
    for k, e in enumerate(errors):
        assert node['geometricError'] == e and len(node['boundingVolume']['box']) == 12
        uris.append(node['content']['uri'])
        assert uris[-1].startswith('content/L%d/' % k), uris[-1]
        node = node.get('children', [None])[0]
    assert node is None
files = sorted(os.path.join(d, f)[len('tiles/'):] for d, _, fs in os.walk('tiles/content') for f in fs)
assert sorted(uris) == files, (len(uris), len(files))
for u in uris:
    tv, tt, _ = terrain_counts('tiles/' + u)
    assert tv > 0 and tt > 0
print('export3d glb checks passed: %d tiles x %d levels, finest %d vertices / %d triangles' % (len(m['tiles']), len(errors), v, t))
PY
  ;;

cesium)
  need node; need chromium; need gdalinfo; need gdallocationinfo
  test -f tiles/tileset.json || "$TNM" export demo --format tiles3d -o tiles
  N=$(find tiles/content -name '*.glb' | wc -l)
  rm -rf www && mkdir www
  ln -s "$NPM/node_modules/cesium/Build/Cesium" www/cesium
  ln -s "$WORK/tiles" www/tiles
  cp "$BROWSER/tileset.html" www/index.html
  python3 -u -m http.server 0 --bind 127.0.0.1 --directory www > http.out 2> http.log &
  SERVER=$!
  trap 'kill $SERVER 2>/dev/null || true' EXIT
  PORT=
  for _ in $(seq 50); do
    PORT=$(sed -n 's/.* port \([0-9]*\).*/\1/p' http.out | head -1)
    [ -n "$PORT" ] && break
    sleep 0.1
  done
  [ -n "$PORT" ] || { echo "FAIL: http.server did not start"; cat http.log; exit 1; }
  s=$(date +%s%N)
  node "$BROWSER/check_tileset.js" "$NPM/node_modules" \
    "http://127.0.0.1:$PORT/index.html?tileset=tiles/tileset.json&contents=$N" shot.png > browser.txt || {
    cat browser.txt; echo "FAIL: the browser run failed"; exit 1; }
  echo "cesium run: $(( ($(date +%s%N) - s) / 1000000 )) ms"
  tail -1 browser.txt > report.json
  gdalinfo -stats shot.png > shot_stats.txt
  # The terrain under each sampled point, from the DEM: the 3x3 posts around it.
  python3 - "$SHARED/rockies_north_prism_dem.tif" "$N" <<'PY'
import json, re, subprocess, sys
dem, n = sys.argv[1], int(sys.argv[2])
r = json.load(open('report.json'))
bad = []
if r['failed']: bad.append('tiles failed: %s' % r['failed'])
if r['errors']: bad.append('page errors: %s' % r['errors'])
if r['problems']: bad.append('browser problems: %s' % r['problems'])
if r['allTilesLoaded'] < 1: bad.append('allTilesLoaded never fired')
loaded = set(u.split('/tiles/', 1)[1] for u in r['loaded'])
if len(loaded) != n: bad.append('%d of %d contents loaded' % (len(loaded), n))
# Every content fetched from the server (its log), with status 200.
log = open('http.log').read()
got = set(re.findall(r'"GET /tiles/(content/\S+\.glb) HTTP/1\.[01]" 200', log))
if got != loaded: bad.append('server log: %d glb fetched, %d loaded' % (len(got), len(loaded)))
# Placement: Cesium's sampled surface height at each tile's centre against the DEM.
info = json.loads(subprocess.check_output(['gdalinfo', '-json', dem]))
gt = info['geoTransform']
for s in r['samples']:
    if s['height'] is None:
        bad.append('no surface under %.4f, %.4f' % (s['lon'], s['lat'])); continue
    px, py = (s['lon'] - gt[0]) / gt[1], (s['lat'] - gt[3]) / gt[5]
    pts = ''.join('%d %d\n' % (int(px) + dx, int(py) + dy) for dx in (-1, 0, 1) for dy in (-1, 0, 1))
    out = subprocess.run(['gdallocationinfo', '-valonly', dem], input=pts, capture_output=True, text=True).stdout
    z = [float(v) for v in out.split() if v.strip()]
    if not z or not (min(z) - 50 <= s['height'] <= max(z) + 50):
        bad.append('height %.1f at %.4f, %.4f outside the DEM posts around it %s' % (s['height'], s['lon'], s['lat'], z))
# The screenshot: not blank (the terrain on a black background).
stats = open('shot_stats.txt').read()
means = [float(v) for v in re.findall(r'STATISTICS_MEAN=([-0-9.e+]+)', stats)]
sds = [float(v) for v in re.findall(r'STATISTICS_STDDEV=([-0-9.e+]+)', stats)]
if len(sds) < 3 or min(sds[:3]) < 10 or min(means[:3]) < 5: bad.append('blank screenshot: means %s stddevs %s' % (means, sds))
if bad:
    print('FAIL:\n  ' + '\n  '.join(bad)); sys.exit(1)
print('cesium checks passed: %d contents loaded in %.1f s, %d height samples on the DEM, screenshot means %s stddevs %s'
      % (len(loaded), r.get('seconds', 0), len(r['samples']), [round(m) for m in means[:3]], [round(s) for s in sds[:3]]))
PY
  ;;
*) echo "check_export3d.sh: unknown mode $MODE"; exit 2 ;;
esac
echo "export3d $MODE passed"
