#!/usr/bin/env python3
"""check_random_networks.py TNM WORK [SEEDS]: random networks over the synthetic DEM in
a tiled job, checked by `tnm qa` and by checks of its own on the exports.

Per seed (default 1,2,3): a tiling, a snap distance and random rivers (running roughly
downhill, some along a tile border line or through a grid corner), roads (crossing the
rivers: bridges) and lakes (some over a border or a corner, crossed by rivers) are drawn;
the job runs at 2 threads and at 1 thread, and
- the two stores' tiles and borders are byte-identical;
- `tnm qa` passes (warnings allowed);
- the finest level, exported as PLY and GPKG, has no edge used more than twice, no open
  edge on an interior tile border (watertight), one z per (x, y);
- every vertex strictly inside an input lake is at the lake's level, the shore too (the
  roads' heights are sampled, so they take the level across a lake as well), except on
  its island (a hole of the polygon), whose posts keep the terrain's heights;
- each river feature that is a simple path, read from its higher end, never rises except
  into a fixed height (a lake level or a bridge's water), which the construction reports.
Half the lakes get an island and a railway is added (bridged over the rivers, joined to
the roads), drawn from an RNG of their own so that each seed's rivers, roads and lakes
are those of earlier versions. The lines never cross themselves (rivers are monotone in
x, roads and the railway in y) and lakes do not overlap, so every job is valid input."""
import csv
import io
import json
import math
import os
import random
import re
import shutil
import subprocess
import sys
from collections import defaultdict

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from job_util import dist_to_ring, inside, read_ply, run  # noqa: E402

TNM, WORK = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
SEEDS = [int(s) for s in (sys.argv[3] if len(sys.argv) > 3 else "1,2,3").split(",")]
HERE = os.path.dirname(os.path.abspath(__file__))
# TNM_RANDOM_WARP=EPSG:4326: the DEM is warped to that CRS first (the job still works in
# UTM 33N), so its posts arrive reprojected and the tile borders cut between them.
WARP = os.environ.get("TNM_RANDOM_WARP", "")
# TNM_RANDOM_POINTS=1: the terrain is the DEM's posts as scattered points (a CSV, each
# post moved up to 3 m at random), so tiles, borders and corners triangulate samples.
POINTS = os.environ.get("TNM_RANDOM_POINTS", "") == "1"
X0, Y0 = 500000.0, 5000000.0  # synthetic_job.py's origin; posts at +5, every 10 m, 1200 x 900 m
CRS = {"type": "name", "properties": {"name": "urn:ogc:def:crs:EPSG::32633"}}


def fc(geoms):
    return {"type": "FeatureCollection", "crs": CRS, "features": [
        {"type": "Feature", "id": i + 1, "properties": {"name": "f%d" % (i + 1)}, "geometry": g}
        for i, g in enumerate(geoms)]}


def draw(rnd, tile, lines_x, lines_y):
    """Random rivers, roads and lakes in local metres (from X0, Y0)."""
    lakes, boxes = [], []
    for k in range(3):
        for _ in range(50):
            w, h = rnd.uniform(40, 110), rnd.uniform(40, 90)
            if k == 0:  # over a grid corner
                cx, cy = rnd.choice(lines_x) + rnd.uniform(-0.4, 0.4) * w, rnd.choice(lines_y) + rnd.uniform(-0.4, 0.4) * h
            elif k == 1:  # over a vertical border
                cx, cy = rnd.choice(lines_x) + rnd.uniform(-0.3, 0.3) * w, rnd.uniform(150, 750)
            else:
                cx, cy = rnd.uniform(150, 1050), rnd.uniform(150, 750)
            b = (cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2)
            if b[0] < 30 or b[1] < 30 or b[2] > 1170 or b[3] > 870:
                continue
            if any(not (b[2] + 15 < o[0] or o[2] + 15 < b[0] or b[3] + 15 < o[1] or o[3] + 15 < b[1]) for o in boxes):
                continue
            boxes.append(b)
            # a convex hexagon in the box
            x0, y0_, x1, y1 = b
            ring = [(x0, (y0_ + y1) / 2), (x0 + 0.3 * (x1 - x0), y0_), (x1 - 0.25 * (x1 - x0), y0_), (x1, (y0_ + y1) / 2),
                    (x1 - 0.3 * (x1 - x0), y1), (x0 + 0.2 * (x1 - x0), y1)]
            lakes.append(ring + ring[:1])
            break
    rivers = []
    # The terrain falls towards the west and the north (z = 200 + 0.05 x - 0.03 y + waves):
    # rivers run from east to west, monotone in x so they never cross themselves.
    for k in range(4):
        pts = []
        if k == 0:  # along a horizontal border line for a while, then off it
            y = rnd.choice(lines_y)
            xs = sorted((rnd.uniform(700, 1150), rnd.uniform(450, 690)), reverse=True)
            pts = [(xs[0] + 40, y + 37), (xs[0], y), (xs[1], y), (xs[1] - 60, y + 45), (40, y + 80)]
        elif k == 1:  # through a grid corner
            cx, cy = rnd.choice(lines_x), rnd.choice(lines_y)
            pts = [(min(cx + 300, 1160), cy - 120), (cx, cy), (max(cx - 280, 40), cy + 110)]
        else:  # a random walk westwards, through a lake when one is near
            x, y = rnd.uniform(900, 1160), rnd.uniform(100, 800)
            target = rnd.choice(lakes) if lakes and rnd.random() < 0.8 else None
            while x > 60:
                pts.append((x, y))
                step = rnd.uniform(35, 90)
                if target and x > (target[0][0] + target[3][0]) / 2:
                    ty = (target[1][1] + target[4][1]) / 2
                    y += max(-40, min(40, (ty - y) * 0.5)) + rnd.uniform(-10, 10)
                else:
                    y += rnd.uniform(-35, 45)
                y = max(20, min(880, y))
                x -= step
            pts.append((max(x, 20), y))
        rivers.append(pts)
    roads = []
    for k in range(3):  # south to north, monotone in y, crossing the rivers
        x = rnd.uniform(100, 1100)
        if k == 0:
            x = rnd.choice(lines_x)  # along a vertical border line
            pts = [(x, 25), (x, 400), (x + rnd.uniform(20, 60), 520), (x + 30, 875)]
        else:
            pts, y = [], 25.0
            while y < 870:
                pts.append((x, y))
                y += rnd.uniform(60, 140)
                x = max(20, min(1180, x + rnd.uniform(-60, 60)))
            pts.append((x, 875.0))
        roads.append(pts)
    return rivers, roads, lakes


def draw_extra(rnd, lakes):
    """Drawn after draw() from an RNG of their own (each seed's rivers, roads and lakes
    stay as they were): an island in about half of the lakes (a smaller hexagon around
    the lake's centre, a hole of the polygon; rivers through the lake cross its shore),
    and a railway crossing the rivers (bridges) and the roads (a node of both)."""
    islands = []
    for ring in lakes:
        if rnd.random() < 0.5:
            islands.append(None)
            continue
        cx = sum(p[0] for p in ring[:-1]) / (len(ring) - 1)
        cy = sum(p[1] for p in ring[:-1]) / (len(ring) - 1)
        xs, ys = [p[0] for p in ring], [p[1] for p in ring]
        cx += rnd.uniform(-0.08, 0.08) * (max(xs) - min(xs))
        cy += rnd.uniform(-0.08, 0.08) * (max(ys) - min(ys))
        k = rnd.uniform(0.25, 0.4)
        hole = [(cx + k * (x - cx), cy + k * (y - cy)) for x, y in ring]
        islands.append(hole[::-1])  # clockwise, as a hole
    x, y, rail = rnd.uniform(100, 1100), 25.0, []
    while y < 870:
        rail.append((x, y))
        y += rnd.uniform(70, 150)
        x = max(20, min(1180, x + rnd.uniform(-50, 50)))
    rail.append((x, 875.0))
    return islands, [rail]


def to_world(pts):
    return [[X0 + x, Y0 + y] for x, y in pts]


def gpkg_layer(path, name):
    r = subprocess.run(["ogr2ogr", "-f", "CSV", "/vsistdout/", path, name, "-lco", "GEOMETRY=AS_WKT"],
                       capture_output=True, text=True)
    if r.returncode:
        return []
    rows = list(csv.DictReader(io.StringIO(r.stdout)))
    for row in rows:
        inner = re.search(r"\((.*)\)", row["WKT"]).group(1).replace("(", "").replace(")", "")
        row["pts"] = [tuple(float(q) for q in t.split()) for t in inner.split(",")]
    return rows


def check_seed(seed):
    rnd = random.Random(seed)
    d = os.path.join(WORK, "seed%d" % seed)
    tile = rnd.choice([250.0, 300.0, 400.0])
    snap = rnd.choice([0, 1, 2])
    run("python3", os.path.join(HERE, "synthetic_job.py"), d, "--tile-size", tile, "--threads", 2,
        "--output", "out/t2")
    if WARP:  # the DEM in geographic degrees: posts reprojected, tile lines off the posts
        run("gdal_translate", "-q", "-a_srs", "EPSG:32633", "-of", "GTiff", os.path.join(d, "dem.asc"),
            os.path.join(d, "dem_utm.tif"))
        run("gdalwarp", "-q", "-overwrite", "-t_srs", WARP, "-r", "bilinear", os.path.join(d, "dem_utm.tif"),
            os.path.join(d, "dem.tif"))
    else:
        run("gdal_translate", "-q", "-a_srs", "EPSG:32633", "-of", "GTiff", os.path.join(d, "dem.asc"),
            os.path.join(d, "dem.tif"))
    # The tiling starts at the first post (5, 5) and ends at the last (1205, 905): its
    # interior lines are at 5 + k * tile.
    lines_x = [5 + k * tile for k in range(1, math.ceil(1200 / tile - 1e-6))]
    lines_y = [5 + k * tile for k in range(1, math.ceil(900 / tile - 1e-6))]
    rivers, roads, lakes = draw(rnd, tile, lines_x, lines_y)
    islands, rails = draw_extra(random.Random(seed + 100003), lakes)
    json.dump(fc([{"type": "LineString", "coordinates": to_world(p)} for p in rivers]),
              open(os.path.join(d, "rivers.geojson"), "w"))
    json.dump(fc([{"type": "LineString", "coordinates": to_world(p)} for p in roads]),
              open(os.path.join(d, "roads.geojson"), "w"))
    json.dump(fc([{"type": "Polygon", "coordinates": [to_world(r)] + ([to_world(h)] if h else [])}
                  for r, h in zip(lakes, islands)]),
              open(os.path.join(d, "lakes.geojson"), "w"))
    json.dump(fc([{"type": "LineString", "coordinates": to_world(p)} for p in rails]),
              open(os.path.join(d, "rails.geojson"), "w"))
    cfg = open(os.path.join(d, "job.yaml")).read().replace("snap: 2", "snap: %d" % snap)
    if POINTS:
        jitter = random.Random(seed + 200003)
        rows = open(os.path.join(d, "dem.asc")).read().split("\n")
        head = {l.split()[0]: float(l.split()[1]) for l in rows[:6]}
        ncols, nrows = int(head["ncols"]), int(head["nrows"])
        with open(os.path.join(d, "points.csv"), "w") as f:
            f.write("x,y,z\n")
            for r in range(nrows):
                zs = rows[6 + r].split()
                for c in range(ncols):
                    x = head["xllcorner"] + 5 + c * 10 + jitter.uniform(-3, 3)
                    y = head["yllcorner"] + 5 + (nrows - 1 - r) * 10 + jitter.uniform(-3, 3)
                    f.write("%.3f,%.3f,%s\n" % (x, y, zs[c]))
        assert "terrain: [{path: dem.tif}]" in cfg
        cfg = cfg.replace("terrain: [{path: dem.tif}]",
                          "terrain: [{path: points.csv, kind: points, z_field: z, crs: 'EPSG:32633'}]")
    assert "snap: %d" % snap in cfg
    lakes_line = "  - {name: lakes, path: lakes.geojson, class: lake, z: sample}\n"
    assert lakes_line in cfg and "bridges: [[road, river]]" in cfg
    cfg = cfg.replace(lakes_line, lakes_line + "  - {name: rails, path: rails.geojson, class: rail, z: sample}\n")
    cfg = cfg.replace("bridges: [[road, river]]", "bridges: [[road, river], [rail, river]]")
    open(os.path.join(d, "job.yaml"), "w").write(cfg)
    open(os.path.join(d, "t1.yaml"), "w").write(cfg.replace("output: out/t2", "output: out/t1"))
    for out in ("out/t1", "out/t2"):
        shutil.rmtree(os.path.join(d, out), ignore_errors=True)
    run(TNM, "run", "job.yaml", "--progress", "none", cwd=d)
    run(TNM, "run", "t1.yaml", "--threads", 1, "--progress", "none", cwd=d)
    store = os.path.join(d, "out/t2")
    man = json.load(open(os.path.join(store, "manifest.json")))
    t = man["tiling"]
    assert WARP or POINTS or abs(t["x0"] - (X0 + 5)) < 1e-6 and abs(t["size_x"] - tile) < 1e-6, (t, tile)
    for sub in ("tiles", "borders"):
        a, b = sorted(os.listdir(os.path.join(d, "out/t1", sub))), sorted(os.listdir(os.path.join(store, sub)))
        assert a == b, (sub, a, b)
        for f in a:
            if open(os.path.join(d, "out/t1", sub, f), "rb").read() != open(os.path.join(store, sub, f), "rb").read():
                sys.exit("seed %d: %s/%s differs between 1 and 2 threads" % (seed, sub, f))
    qa = subprocess.run([TNM, "qa", store, "-o", os.path.join(d, "qa"), "--no-render"], capture_output=True, text=True)
    first = qa.stdout.splitlines()[0] if qa.stdout else qa.stderr
    problems = [] if first == "PASS" else ["tnm qa: " + first]

    finest = len(man["levels"]) - 1
    ply, gpkg = os.path.join(d, "finest.ply"), os.path.join(d, "finest.gpkg")
    for fmt_, path in (("ply", ply), ("gpkg", gpkg)):
        if os.path.exists(path):
            os.remove(path)
        run(TNM, "export", store, "--level", finest, "--format", fmt_, "-o", path)
    V, F = read_ply(ply)
    # Mesh: manifold, watertight across interior tile borders, one z per position.
    edges = defaultdict(int)
    for f in F:
        for k in range(3):
            a, b = V[f[k]][:2], V[f[(k + 1) % 3]][:2]
            edges[(min(a, b), max(a, b))] += 1
    gx = {t["x0"] + i * t["size_x"] for i in range(1, t["cols"])}
    gy = {t["y0"] + j * t["size_y"] for j in range(1, t["rows"])}
    if any(n > 2 for n in edges.values()):
        problems.append("non-manifold edges: %d" % sum(n > 2 for n in edges.values()))
    cracks = [e for e, n in edges.items() if n == 1 and ((e[0][0] == e[1][0] and e[0][0] in gx) or
                                                         (e[0][1] == e[1][1] and e[0][1] in gy))]
    if cracks:
        problems.append("open edges on interior tile borders: %d, e.g. %s" % (len(cracks), cracks[0]))
    z_at = {}
    for v in V:
        if z_at.setdefault(v[:2], v[2]) != v[2]:
            problems.append("two heights at %s" % (v[:2],))
            break
    # Lakes flat, inside and on the shore (sampled roads too: only given heights stay).
    shore = defaultdict(list)
    for r in gpkg_layer(gpkg, "lakes"):
        shore[r["feature"]].extend(p[2] for p in r["pts"])
    def in_water(v, i):  # strictly inside lake i's water (not on a shore, not on its island)
        w = [(X0 + x, Y0 + y) for x, y in lakes[i]]
        if not (inside(v[0], v[1], w) and dist_to_ring(v[0], v[1], w) > 1e-3):
            return False
        if islands[i] is None:
            return True
        h = [(X0 + x, Y0 + y) for x, y in islands[i]]
        return not inside(v[0], v[1], h) and dist_to_ring(v[0], v[1], h) > 1e-3

    # A post on a road, railway or river takes its height (a road across an island between
    # its shore crossings is at the level): not the island's own.
    on_networks = {p[:2] for layer in ("roads", "rails", "rivers") for r in gpkg_layer(gpkg, layer) for p in r["pts"]}
    for i, ring in enumerate(lakes):
        w = [(X0 + x, Y0 + y) for x, y in ring]
        zs = shore.get(str(i + 1), [])
        if not zs:
            problems.append("lake %d has no shore in the level" % (i + 1))
            continue
        level = min(zs)
        if max(zs) - level > 1e-6:
            problems.append("lake %d shore not flat: %.4f .. %.4f" % (i + 1, level, max(zs)))
        xs, ys = [p[0] for p in w], [p[1] for p in w]
        off = [v for v in V if min(xs) < v[0] < max(xs) and min(ys) < v[1] < max(ys) and in_water(v, i)
               and abs(v[2] - level) > 1e-6]
        if off:
            problems.append("lake %d: %d interior vertices off its level %.4f, e.g. %s" % (i + 1, len(off), level, off[0]))
        if islands[i] is not None:  # land: its DEM posts keep the terrain's heights
            h = [(X0 + x, Y0 + y) for x, y in islands[i]]
            post = lambda v: (v[0] - X0 - 5) % 10 == 0 and (v[1] - Y0 - 5) % 10 == 0
            land = [v for v in V if post(v) and v[:2] not in on_networks and inside(v[0], v[1], h)
                    and dist_to_ring(v[0], v[1], h) > 2.5]
            if land and all(abs(v[2] - level) <= 1e-6 for v in land):
                problems.append("lake %d: its island's %d vertices are all at the level (flooded)" % (i + 1, len(land)))
    # Rivers downhill per feature, from the higher end; a rise only into a fixed height.
    fixed = {p[:2] for r in gpkg_layer(gpkg, "lakes") for p in r["pts"]}
    fixed |= {r["pts"][0][:2] for r in gpkg_layer(gpkg, "bridges")}
    for v in V:
        if any(in_water(v, i) for i in range(len(lakes))):
            fixed.add(v[:2])
    by_feature = defaultdict(list)
    for r in gpkg_layer(gpkg, "rivers"):
        by_feature[r["feature"]].append(r["pts"])
    for fid, chains in sorted(by_feature.items()):
        adj, z = defaultdict(set), {}
        for c in chains:
            for a, b in zip(c[:-1], c[1:]):
                adj[a[:2]].add(b[:2])
                adj[b[:2]].add(a[:2])
                z[a[:2]], z[b[:2]] = a[2], b[2]
        ends = [k for k, n in adj.items() if len(n) == 1]
        if len(ends) != 2 or any(len(n) > 2 for n in adj.values()):
            continue  # cut into parts by the domain, or a ring
        hi, lo = sorted(ends, key=lambda k: -z[k])
        seq, prev = [hi], None
        while seq[-1] != lo:
            nxt = [q for q in adj[seq[-1]] if q != prev]
            prev = seq[-1]
            seq.append(nxt[0])
        rises = [(z[b] - z[a], b) for a, b in zip(seq[:-1], seq[1:]) if z[b] > z[a] + 1e-6 and b not in fixed]
        if rises:
            problems.append("river %s rises %d time(s) downstream from its higher end, +%.3f m at %s"
                            % (fid, len(rises), max(rises)[0], max(rises)[1]))
    print("seed %d: tile %g m, snap %d, %d lakes (%d with an island), %d rivers, %d roads, %d railway; finest level "
          "%d vertices, %d triangles; %s"
          % (seed, tile, snap, len(lakes), sum(h is not None for h in islands), len(rivers), len(roads), len(rails),
             len(V), len(F),
             "ok" if not problems else "%d problem(s)" % len(problems)))
    for p in problems:
        print("   ", p)
    return not problems


os.makedirs(WORK, exist_ok=True)
results = [check_seed(s) for s in SEEDS]
sys.exit(0 if all(results) else 1)
