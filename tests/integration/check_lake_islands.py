#!/usr/bin/env python3
"""check_lake_islands.py TNM WORK: one lake over nearly the whole synthetic DEM, with two
islands (hills), in a job of 250 m tiles: one island inside a tile that lies wholly in the
lake (the tile holds the island's ring and nothing of the lake's outline), one across a
tile border. The job must pass `tnm qa`, and in the finest level every post in the water
is at the lake's level while every post on an island (farther than the snap distance
from its shore) keeps the terrain's height, above the level: a tile that read an
island's ring as the lake flooded the island."""
import json
import math
import os
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from job_util import dist_to_ring, inside, read_ply, run  # noqa: E402

TNM, WORK = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
HERE = os.path.dirname(os.path.abspath(__file__))
X0, Y0 = 500000.0, 5000000.0
CRS = {"type": "name", "properties": {"name": "urn:ogc:def:crs:EPSG::32633"}}


def hexagon(cx, cy, r):  # closed
    h = [(cx + r * math.cos(math.pi / 3 * k), cy + r * math.sin(math.pi / 3 * k)) for k in range(6)]
    return h + h[:1]


shutil.rmtree(WORK, ignore_errors=True)
# Tiles of 250 m from the first post (5, 5): tile 1_1 is x, y in [255, 505].
islands = [hexagon(380, 380, 45), hexagon(505, 650, 45)]
run("python3", os.path.join(HERE, "synthetic_job.py"), WORK, "--tile-size", 250, "--output", "out/job",
    "--bump", 380, 380, 40, 30, "--bump", 505, 650, 40, 30)
run("gdal_translate", "-q", "-a_srs", "EPSG:32633", "-of", "GTiff", os.path.join(WORK, "dem.asc"),
    os.path.join(WORK, "dem.tif"))
outer = [(30, 30), (1170, 30), (1170, 870), (30, 870), (30, 30)]
world = lambda ring: [[X0 + x, Y0 + y] for x, y in ring]
lake = {"type": "Polygon", "coordinates": [world(outer)] + [world(h[::-1]) for h in islands]}
json.dump({"type": "FeatureCollection", "crs": CRS, "features": [
    {"type": "Feature", "id": 1, "properties": {"name": "lake"}, "geometry": lake}]},
    open(os.path.join(WORK, "lakes.geojson"), "w"))
cfg = open(os.path.join(WORK, "job.yaml")).read()
kept = [l for l in cfg.splitlines(True) if "rivers.geojson" not in l and "roads.geojson" not in l]
cfg = "".join(kept).replace("bridges: [[road, river]]", "bridges: []")
assert "lakes.geojson" in cfg and "rivers.geojson" not in cfg, cfg
open(os.path.join(WORK, "job.yaml"), "w").write(cfg)
run(TNM, "run", "job.yaml", "--progress", "none", cwd=WORK)
store = os.path.join(WORK, "out/job")
qa = subprocess.run([TNM, "qa", store, "-o", os.path.join(WORK, "qa"), "--no-render"], capture_output=True, text=True)
problems = [] if qa.stdout.startswith("PASS") else ["tnm qa: " + (qa.stdout.splitlines() or [qa.stderr])[0]]
man = json.load(open(os.path.join(store, "manifest.json")))
assert man["tiling"]["cols"] >= 4 and man["tiling"]["rows"] >= 3, man["tiling"]
ply = os.path.join(WORK, "finest.ply")
run(TNM, "export", store, "--level", len(man["levels"]) - 1, "--format", "ply", "-o", ply)
V, _ = read_ply(ply)
posts = [(v[0] - X0, v[1] - Y0, v[2]) for v in V if (v[0] - X0 - 5) % 10 == 0 and (v[1] - Y0 - 5) % 10 == 0]
water = [p for p in posts if inside(p[0], p[1], outer) and dist_to_ring(p[0], p[1], outer) > 2.5 and
         all(not inside(p[0], p[1], i) and dist_to_ring(p[0], p[1], i) > 2.5 for i in islands)]
level = min(p[2] for p in water)
off = [p for p in water if abs(p[2] - level) > 1e-6]
if off:
    problems.append("%d water posts off the level %.4f, e.g. %s" % (len(off), level, off[0]))
for k, isl in enumerate(islands):
    land = [p for p in posts if inside(p[0], p[1], isl) and dist_to_ring(p[0], p[1], isl) > 2.5]
    flooded = [p for p in land if abs(p[2] - level) <= 1e-6]
    if len(land) < 20:
        problems.append("island %d: only %d posts found" % (k + 1, len(land)))
    if flooded:
        problems.append("island %d: %d of its %d posts flooded to the level %.4f, e.g. %s"
                        % (k + 1, len(flooded), len(land), level, flooded[0]))
print("lake level %.4f, %d water posts, islands %s: %s" % (
    level, len(water), [sum(inside(p[0], p[1], i) for p in posts) for i in islands],
    "ok" if not problems else "; ".join(problems)))
sys.exit(1 if problems else 0)
