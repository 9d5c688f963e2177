#!/usr/bin/env bash
# check_qa.sh TNM WORK SHARED CONFIGS: `tnm qa` and `tnm render` through the CLI on the
# demo job: the clean demo gives PASS (exit 0), renders have the asked size and are not
# blank (gdalinfo -stats), a store whose manifest no longer matches a tile gives FAIL
# (exit 1). Leaves WORK/qa_report for check_qa_html.sh.
set -euo pipefail
TNM=$1; WORK=$2; SHARED=$3; CONFIGS=$4
mkdir -p "$WORK"; cd "$WORK"
sed -e "s#output: [^,}]*#output: $WORK/qa_demo#" -e "s#\.\./\.\./shared/data#$SHARED#g" "$CONFIGS/demo.yaml" > qa_demo.yaml
"$TNM" run qa_demo.yaml --threads 2 > qa_run.txt

# The clean demo passes; report.json says so first.
rm -rf qa_report
"$TNM" qa qa_demo -o qa_report | tee qa.txt
head -1 qa.txt | grep -qx "PASS"
python3 - <<'PY'
import json
r = json.load(open("qa_report/report.json"))
assert list(r)[0] == "status" and r["status"] == "PASS", r["status_line"]
assert len(r["levels"]) == 5 and all(l["max_error"] <= l["tolerance"] + 1e-6 for l in r["levels"])
assert any(b["compared"] for b in r["borders"]["list"]), "no border compared"
assert r["hydrology"]["lakes"]["links"] > 0 and r["hydrology"]["rivers"]["links"] > 0
assert {x["file"] for x in r["renders"]} >= {"render_finest.png", "render_coarsest.png", "render_worst.png"}
print("qa report ok:", r["status_line"])
PY

# stddev_ok FILE MIN: band 1's standard deviation (gdalinfo -stats) is above MIN.
stddev_ok() {
  local sd
  sd=$(gdalinfo -stats "$1" | sed -n 's/.*STATISTICS_STDDEV=\([0-9.]*\).*/\1/p' | head -1)
  rm -f "$1.aux.xml"
  python3 -c "import sys; sd=float('$sd' or 0); print('$1 stddev', sd); sys.exit(0 if sd > $2 else 1)"
}
size_is() {  # size_is FILE W H
  gdalinfo "$1" | grep -q "^Size is $2, $3\$" || { gdalinfo "$1" | grep "^Size is"; echo "expected $2 x $3"; return 1; }
}

# Renders: a level of the whole store, and two levels side by side over an area.
"$TNM" render qa_demo --level 0 --size 640 -o render_l0.png
H=$(python3 -c "
import json; t=json.load(open('qa_demo/manifest.json'))['tiling']
print(min(4*640, max(1, round(640*(t['y_end']-t['y0'])/(t['x_end']-t['x0'])))))")
size_is render_l0.png 640 "$H"
stddev_ok render_l0.png 10
"$TNM" render qa_demo --compare 4,0 --wireframe --size 300 --aoi 300000,4700000,500000,4850000 -o render_cmp.png
size_is render_cmp.png 608 225
stddev_ok render_cmp.png 10
# A lon/lat box (--aoi-crs): the picture covers its extent in UTM (edges densified).
"$TNM" render qa_demo --level 2 --size 400 --aoi -107.25,43.1,-105.4,44.05 --aoi-crs EPSG:4326 -o render_ll.png
H=$(python3 - <<'PY'
import subprocess
x0, y0, x1, y1 = -107.25, 43.1, -105.4, 44.05
pts = [(x0 + (x1 - x0) * i / 20, y) for i in range(21) for y in (y0, y1)] + \
      [(x, y0 + (y1 - y0) * i / 20) for i in range(21) for x in (x0, x1)]
out = subprocess.run(["gdaltransform", "-s_srs", "EPSG:4326", "-t_srs", "EPSG:32613", "-output_xy"],
                     input="".join("%r %r\n" % p for p in pts), capture_output=True, text=True, check=True).stdout.split()
xs, ys = [float(v) for v in out[0::2]], [float(v) for v in out[1::2]]
print(round(400 * (max(ys) - min(ys)) / (max(xs) - min(xs))))
PY
)
python3 -c "
import struct, sys; b = open('render_ll.png', 'rb').read(24); w, h = struct.unpack('>II', b[16:24])
assert w == 400 and abs(h - $H) <= 1, (w, h, $H); print('render --aoi-crs ok: %dx%d' % (w, h))"
stddev_ok render_ll.png 10
# Bad requests are usage errors.
set +e
"$TNM" render qa_demo --level 7 -o bad.png; rc1=$?
"$TNM" render qa_demo --level 1 --aoi 1,2,3 -o bad.png; rc2=$?
"$TNM" render qa_demo --level 1 --aoi-crs EPSG:4326 -o bad.png; rc3=$?
set -e
[ "$rc1" -eq 2 ] && [ "$rc2" -eq 2 ] && [ "$rc3" -eq 2 ] ||
  { echo "bad render requests: exit $rc1, $rc2, $rc3 (expected 2)"; exit 1; }

# A store whose manifest no longer matches a tile fails, with exit code 1.
rm -rf qa_broken qa_broken_report; cp -r qa_demo qa_broken
python3 - <<'PY'
import json
m = json.load(open("qa_broken/manifest.json"))
m["tiles"][0]["bytes"] += 1
json.dump(m, open("qa_broken/manifest.json", "w"), indent=2)
PY
set +e
"$TNM" qa qa_broken -o qa_broken_report --no-render > qa_broken.txt; rc=$?
set -e
cat qa_broken.txt
[ "$rc" -eq 1 ] || { echo "tnm qa on a broken store exited $rc, expected 1"; exit 1; }
head -1 qa_broken.txt | grep -q "^FAIL: tile_checksum: tile 0_0"
echo "qa checks passed"
