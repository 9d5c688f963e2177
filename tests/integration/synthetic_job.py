#!/usr/bin/env python3
"""synthetic_job.py DIR [options]: writes a small tiled job into DIR: dem.asc (ESRI ASCII
grid, EPSG:32633, posts every 10 m from (500005, 5000005)), rivers/roads/lakes GeoJSON and
job.yaml, for the resume, crash and fault tests. Local coordinates below are metres from
(500000, 5000000). Options:
  --cols N --rows N       posts (default 121 x 91)
  --bump X Y R H          add a cosine bump of height H and radius R at local (X, Y)
  --hole X Y R            posts within R of local (X, Y) are nodata (a void, or water)
  --road4 X Y             the middle vertex of road 4 (default 380 470)
  --tile-size S           tiling.tile_size (default 300)
  --tolerances A,B,C      levels.tolerances (default 0.25,1,4)
  --threads N             job.threads (default 1)
  --output PATH           job.output (default out/job)
The caller turns dem.asc into dem.tif with gdal_translate."""
import argparse
import math
import os

ap = argparse.ArgumentParser()
ap.add_argument("dir")
ap.add_argument("--cols", type=int, default=121)
ap.add_argument("--rows", type=int, default=91)
ap.add_argument("--bump", type=float, nargs=4, action="append", default=[])
ap.add_argument("--hole", type=float, nargs=3, action="append", default=[])
ap.add_argument("--road4", type=float, nargs=2, default=[380, 470])
ap.add_argument("--tile-size", type=float, default=300)
ap.add_argument("--tolerances", default="0.25,1,4")
ap.add_argument("--threads", type=int, default=1)
ap.add_argument("--output", default="out/job")
a = ap.parse_args()
os.makedirs(a.dir, exist_ok=True)
W, H = (a.cols - 1) * 10.0, (a.rows - 1) * 10.0  # local extent of the posts (+5)


def height(x, y):
    z = 200 + 0.05 * x - 0.03 * y + 8 * math.sin(x / 70.0) * math.cos(y / 55.0) + 3 * math.sin(x / 17.0 + y / 23.0)
    for bx, by, r, h in a.bump:
        d = math.hypot(x - bx, y - by)
        if d < r:
            z += h * 0.5 * (1 + math.cos(math.pi * d / r))
    return z


def in_hole(x, y):
    return any(math.hypot(x - hx, y - hy) <= r for hx, hy, r in a.hole)


with open(os.path.join(a.dir, "dem.asc"), "w") as f:
    f.write(f"ncols {a.cols}\nnrows {a.rows}\nxllcorner 500000\nyllcorner 5000000\ncellsize 10\nNODATA_value -9999\n")
    for r in range(a.rows):
        y = 5 + (a.rows - 1 - r) * 10.0
        f.write(" ".join("%.3f" % height(5 + c * 10.0, y) if not in_hole(5 + c * 10.0, y) else "-9999"
                         for c in range(a.cols)) + "\n")

CRS = '"crs":{"type":"name","properties":{"name":"urn:ogc:def:crs:EPSG::32633"}}'


def fc(feats):
    return '{"type":"FeatureCollection",%s,"features":[%s]}' % (CRS, ",".join(feats))


def scale(pts):  # the layout is drawn for 121 x 91 posts; stretch it to the grid
    return [[500000 + x * W / 1200.0, 5000000 + y * H / 900.0] for x, y in pts]


def line(fid, pts):
    return ('{"type":"Feature","id":%d,"properties":{"name":"f%d"},"geometry":{"type":"LineString",'
            '"coordinates":%s}}' % (fid, fid, scale(pts)))


def poly(fid, pts):
    return ('{"type":"Feature","id":%d,"properties":{},"geometry":{"type":"Polygon","coordinates":[%s]}}'
            % (fid, scale(pts + pts[:1])))


open(os.path.join(a.dir, "rivers.geojson"), "w").write(fc([
    line(1, [(40, 860), (260, 700), (420, 520), (640, 430), (900, 250), (1160, 60)]),
    line(2, [(605, 880), (605, 640), (605, 400), (640, 430)]),
]))
open(os.path.join(a.dir, "roads.geojson"), "w").write(fc([
    line(1, [(30, 60), (400, 320), (800, 610), (1180, 880)]),
    line(2, [(205, 205), (305, 305), (405, 405)]),
    line(3, [(880, 80), (920, 300), (880, 500), (920, 700), (880, 860)]),
    line(4, [(340, 440), tuple(a.road4), (420, 430)]),  # inside tile 1_1 of the 300 m tiling
]))
open(os.path.join(a.dir, "lakes.geojson"), "w").write(fc([poly(1, [(830, 560), (990, 560), (990, 680), (830, 680)])]))
open(os.path.join(a.dir, "job.yaml"), "w").write(f"""job: {{name: synthetic, output: {a.output}, threads: {a.threads}}}
crs: auto
terrain: [{{path: dem.tif}}]
networks:
  - {{name: rivers, path: rivers.geojson, class: river, z: sample}}
  - {{name: roads, path: roads.geojson, class: road, z: sample}}
  - {{name: lakes, path: lakes.geojson, class: lake, z: sample}}
tiling: {{tile_size: {a.tile_size:g}, halo: 30}}
levels: {{tolerances: [{a.tolerances}]}}
rules: {{snap: 2, bridges: [[road, river]]}}
""")
