#!/usr/bin/env python3
"""check_export.py CHECK ARGS...: checks of `tnm export` outputs, independent of tnm's code.

  clip CLIPPED.ply FULL.ply FINEST.ply MINX MINY MAXX MAXY EPS
      The AOI-clipped level is watertight (no edge in more than two triangles, every
      boundary edge on the AOI box or along the unclipped level's boundary), its
      vertices lie in the box and on the unclipped surface, its area is the area of
      box ∩ unclipped surface (1e-9 relative), and at every finest-level vertex inside
      the box it equals the unclipped surface and is within EPS of the vertex.
  whole WHOLE.ply MINX MINY MAXX MAXY
      Whole-triangle mode: manifold, no boundary edge inside the AOI box, every
      triangle meets the box.
  tiles MERGED.ply MANIFEST TILE.ply...
      Per-tile exports (an AOI of each tile's box) against the merged level: the merged
      vertex count is the sum over tiles minus the copies of shared vertices, and every
      shared vertex lies on an interior grid line of the tiling.
  same_vertices A.ply B.obj
      The PLY and the OBJ hold the same vertices, bit for bit, in the same order.
  same_mesh A.ply B.ply
      The same triangles and heights (A reprojected from B), no two vertices at one place.
  landxml FILE.xml VERTICES TRIANGLES
  graph FILE (graphml|geojson) NODES_CSV MANIFEST
      The graph has one node per distinct (network, x, y) of the store's tile nodes
      (NODES_CSV: ogr2ogr CSV of a whole-store gpkg "nodes" layer, GEOMETRY=AS_XYZ) and
      one link per tile link (the manifest summary's count).
"""
import csv
import json
import math
import sys
import xml.etree.ElementTree as ET
from collections import Counter, defaultdict

from check_watertight import read_ply  # binary PLY from tnm export: (vertices, faces)


def fail(msg):
    print("FAIL:", msg)
    sys.exit(1)


class Locator:
    """Bucket grid over a surface's triangles; z on the triangle holding p."""

    def __init__(self, verts, faces, side=128):
        self.v, self.f = verts, faces
        xs = [p[0] for p in verts]
        ys = [p[1] for p in verts]
        self.x0, self.y0, self.x1, self.y1 = min(xs), min(ys), max(xs), max(ys)
        self.side = side
        self.cells = defaultdict(list)
        for t, (a, b, c) in enumerate(faces):
            tx = [verts[a][0], verts[b][0], verts[c][0]]
            ty = [verts[a][1], verts[b][1], verts[c][1]]
            for r in range(self.row(min(ty)), self.row(max(ty)) + 1):
                for k in range(self.col(min(tx)), self.col(max(tx)) + 1):
                    self.cells[r * side + k].append(t)

    def col(self, x):
        return min(self.side - 1, max(0, int((x - self.x0) / max(self.x1 - self.x0, 1e-300) * self.side)))

    def row(self, y):
        return min(self.side - 1, max(0, int((y - self.y0) / max(self.y1 - self.y0, 1e-300) * self.side)))

    def z(self, x, y, slack=1e-9):
        for t in self.cells.get(self.row(y) * self.side + self.col(x), []):
            a, b, c = (self.v[i] for i in self.f[t])
            det = (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1])
            if det <= 0:
                continue
            u = ((x - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (y - a[1])) / det
            v = ((b[0] - a[0]) * (y - a[1]) - (x - a[0]) * (b[1] - a[1])) / det
            if u >= -slack and v >= -slack and u + v <= 1 + slack:
                return a[2] + u * (b[2] - a[2]) + v * (c[2] - a[2])
        return None


def edge_uses(faces):
    uses = Counter()
    for f in faces:
        for i in range(3):
            a, b = f[i], f[(i + 1) % 3]
            uses[(min(a, b), max(a, b))] += 1
    return uses


def clip_poly_to_box(poly, box):
    minx, miny, maxx, maxy = box

    def clip(poly, inside, cross):
        out = []
        for i in range(len(poly)):
            p, q = poly[i], poly[(i + 1) % len(poly)]
            if inside(p):
                out.append(p)
            if inside(p) != inside(q):
                out.append(cross(p, q))
        return out

    def at_x(p, q, x):
        return (x, p[1] + (x - p[0]) / (q[0] - p[0]) * (q[1] - p[1]))

    def at_y(p, q, y):
        return (p[0] + (y - p[1]) / (q[1] - p[1]) * (q[0] - p[0]), y)

    for inside, cross in ((lambda p: p[0] >= minx, lambda p, q: at_x(p, q, minx)),
                          (lambda p: p[0] <= maxx, lambda p, q: at_x(p, q, maxx)),
                          (lambda p: p[1] >= miny, lambda p, q: at_y(p, q, miny)),
                          (lambda p: p[1] <= maxy, lambda p, q: at_y(p, q, maxy))):
        if not poly:
            break
        poly = clip(poly, inside, cross)
    return poly


def area(poly):
    return 0.5 * sum(poly[i][0] * poly[(i + 1) % len(poly)][1] - poly[(i + 1) % len(poly)][0] * poly[i][1]
                     for i in range(len(poly))) if len(poly) >= 3 else 0.0


def seg_dist(p, a, b):
    dx, dy = b[0] - a[0], b[1] - a[1]
    L = dx * dx + dy * dy
    t = 0 if L == 0 else max(0.0, min(1.0, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / L))
    return math.hypot(a[0] + t * dx - p[0], a[1] + t * dy - p[1])


def check_clip(clipped, full, finest, minx, miny, maxx, maxy, eps):
    box = (float(minx), float(miny), float(maxx), float(maxy))
    eps = float(eps)
    cv, cf = read_ply(clipped)
    fv, ff = read_ply(full)
    nv, _ = read_ply(finest)
    if len(set(cv)) != len(cv):
        fail("duplicate vertices")
    uses = edge_uses(cf)
    if any(n > 2 for n in uses.values()):
        fail("an edge in more than two triangles")
    scale = max(box[2] - box[0], box[3] - box[1])
    tol = 1e-9 * max(abs(c) for c in box)
    full_boundary = [(fv[a][:2], fv[b][:2]) for (a, b), n in edge_uses(ff).items() if n == 1]

    def on_box(p):
        return (abs(p[0] - box[0]) <= tol or abs(p[0] - box[2]) <= tol or abs(p[1] - box[1]) <= tol
                or abs(p[1] - box[3]) <= tol)

    def on_full_boundary(p, q):
        m = ((p[0] + q[0]) / 2, (p[1] + q[1]) / 2)
        return any(seg_dist(p, a, b) <= tol and seg_dist(q, a, b) <= tol and seg_dist(m, a, b) <= tol
                   for a, b in full_boundary)

    cracks = 0
    for (a, b), n in uses.items():
        if n != 1:
            continue
        p, q = cv[a], cv[b]
        same_side = ((abs(p[0] - box[0]) <= tol and abs(q[0] - box[0]) <= tol) or
                     (abs(p[0] - box[2]) <= tol and abs(q[0] - box[2]) <= tol) or
                     (abs(p[1] - box[1]) <= tol and abs(q[1] - box[1]) <= tol) or
                     (abs(p[1] - box[3]) <= tol and abs(q[1] - box[3]) <= tol))
        if not same_side and not on_full_boundary(p, q):
            cracks += 1
    if cracks:
        fail("%d boundary edges inside the AOI (cracks)" % cracks)
    loc_full = Locator(fv, ff)
    for p in cv:
        if not (box[0] - tol <= p[0] <= box[2] + tol and box[1] - tol <= p[1] <= box[3] + tol):
            fail("vertex outside the AOI: %r" % (p,))
        z = loc_full.z(p[0], p[1], 1e-7)
        if z is None or abs(z - p[2]) > 1e-6:
            fail("vertex not on the unclipped surface: %r (%r)" % (p, z))
    a_clip = sum(area([cv[i][:2] for i in f]) for f in cf)
    a_full = sum(area(clip_poly_to_box([fv[i][:2] for i in f], box)) for f in ff)
    if abs(a_clip - a_full) > 1e-9 * a_full:
        fail("area %.6f != area of AOI ∩ surface %.6f" % (a_clip, a_full))
    loc_clip = Locator(cv, cf)
    checked, worst = 0, 0.0
    for p in nv:
        if not (box[0] < p[0] < box[2] and box[1] < p[1] < box[3]):
            continue
        zc = loc_clip.z(p[0], p[1])
        zf = loc_full.z(p[0], p[1])
        if zf is None:
            continue  # outside the level's surface (none here: same domain)
        if zc is None:
            fail("finest vertex %r in the AOI but not on the clipped surface" % (p,))
        if abs(zc - zf) > 1e-6:
            fail("clipped surface %.9f != unclipped %.9f at %r" % (zc, zf, p))
        worst = max(worst, abs(p[2] - zc))
        checked += 1
    if worst > eps + 1e-6:
        fail("finest vertex off the clipped surface by %.6f > eps %.6f" % (worst, eps))
    print("clip ok: %d vertices, %d triangles, area %.1f, %d finest vertices within %.3f <= eps %.3f"
          % (len(cv), len(cf), a_clip, checked, worst, eps))


def check_whole(path, minx, miny, maxx, maxy):
    box = tuple(map(float, (minx, miny, maxx, maxy)))
    v, f = read_ply(path)
    uses = edge_uses(f)
    if any(n > 2 for n in uses.values()):
        fail("an edge in more than two triangles")
    # A boundary edge with a point strictly inside the AOI would have a neighbour that
    # meets the AOI, which whole-triangle mode keeps: no such edge may exist.
    for (a, b), n in uses.items():
        m = ((v[a][0] + v[b][0]) / 2, (v[a][1] + v[b][1]) / 2)
        if n == 1 and box[0] < m[0] < box[2] and box[1] < m[1] < box[3]:
            fail("boundary edge inside the AOI: %r %r" % (v[a], v[b]))
    for t in f:
        xs = [v[i][0] for i in t]
        ys = [v[i][1] for i in t]
        if max(xs) <= box[0] or min(xs) >= box[2] or max(ys) <= box[1] or min(ys) >= box[3]:
            fail("a kept triangle does not meet the AOI")
    print("whole triangles ok: %d triangles" % len(f))


def check_tiles(merged, manifest, *tiles):
    mv, _ = read_ply(merged)
    t = json.load(open(manifest))["tiling"]
    xl = [t["x0"] + c * t["size_x"] for c in range(1, t["cols"])]
    yl = [t["y0"] + r * t["size_y"] for r in range(1, t["rows"])]
    mult = Counter()
    total = 0
    for path in tiles:
        v, _ = read_ply(path)
        total += len(v)
        mult.update(set(v))
    if set(mult) != set(mv):
        fail("the per-tile vertices are not the merged vertices")
    shared = sum(n - 1 for n in mult.values())
    if len(mv) != total - shared:
        fail("merged %d != sum over tiles %d - shared %d" % (len(mv), total, shared))
    off = [p for p, n in mult.items() if n > 1 and not (any(p[0] == x for x in xl) or any(p[1] == y for y in yl))]
    if off:
        fail("%d shared vertices off the tile borders, e.g. %r" % (len(off), off[0]))
    print("tiles ok: %d tiles, %d tile vertices, %d shared copies, merged %d" % (len(tiles), total, shared, len(mv)))


def check_same_vertices(ply, obj):
    pv, pf = read_ply(ply)
    ov, of = [], []
    for line in open(obj):
        if line.startswith("v "):
            ov.append(tuple(float(s) for s in line.split()[1:4]))
        elif line.startswith("f "):
            of.append(tuple(int(s) - 1 for s in line.split()[1:4]))
    if pv != ov or [tuple(f) for f in pf] != of:
        fail("PLY and OBJ differ")
    print("same vertices ok: %d" % len(pv))


def check_same_mesh(a, b):
    av, af = read_ply(a)
    bv, bf = read_ply(b)
    if af != bf or len(av) != len(bv) or any(p[2] != q[2] for p, q in zip(av, bv)):
        fail("%s and %s differ in triangles or heights" % (a, b))
    if len(set((p[0], p[1]) for p in av)) != len(av):
        fail("%s: two vertices at one position" % a)
    print("same mesh ok: %d vertices, %d triangles" % (len(av), len(af)))


def check_landxml(path, nv, nt):
    ns = {"l": "http://www.landxml.org/schema/LandXML-1.2"}
    root = ET.parse(path).getroot()
    if root.tag != "{http://www.landxml.org/schema/LandXML-1.2}LandXML":
        fail("root is %s" % root.tag)
    if root.find("l:Units/l:Metric", ns) is None:
        fail("no Units/Metric")
    pts = root.findall(".//l:Surface/l:Definition/l:Pnts/l:P", ns)
    faces = root.findall(".//l:Surface/l:Definition/l:Faces/l:F", ns)
    if len(pts) != int(nv) or len(faces) != int(nt):
        fail("%d points, %d faces; expected %s, %s" % (len(pts), len(faces), nv, nt))
    if [int(p.get("id")) for p in pts] != list(range(1, len(pts) + 1)):
        fail("point ids are not 1..n")
    for f in faces:
        if any(not 1 <= int(i) <= len(pts) for i in f.text.split()):
            fail("face refers to a missing point")
    bl = root.findall(".//l:Surface/l:SourceData/l:Breaklines/l:Breakline", ns)
    print("landxml ok: %d points, %d faces, %d breaklines" % (len(pts), len(faces), len(bl)))


def check_graph(path, kind, nodes_csv, manifest):
    positions = set()
    tile_nodes = 0
    for row in csv.DictReader(open(nodes_csv)):
        tile_nodes += 1
        positions.add((row["network"], row["X"], row["Y"]))
    links = json.load(open(manifest))["summary"]["links"]
    if kind == "graphml":
        ns = "{http://graphml.graphdrawing.org/xmlns}"
        g = ET.parse(path).getroot().find(ns + "graph")
        n = len(g.findall(ns + "node"))
        e = len(g.findall(ns + "edge"))
    else:
        feats = json.load(open(path))["features"]
        n = sum(1 for f in feats if f["properties"]["element"] == "node")
        e = sum(1 for f in feats if f["properties"]["element"] == "edge")
    if n != len(positions) or e != links:
        fail("graph %d nodes, %d links; store: %d distinct node positions (%d tile nodes), %d links"
             % (n, e, len(positions), tile_nodes, links))
    print("graph ok (%s): %d nodes (%d tile nodes, %d shared copies), %d links"
          % (kind, n, tile_nodes, tile_nodes - n, e))


if __name__ == "__main__":
    checks = {"clip": check_clip, "tiles": check_tiles, "same_vertices": check_same_vertices, "same_mesh": check_same_mesh, "whole": check_whole,
              "landxml": check_landxml, "graph": check_graph}
    checks[sys.argv[1]](*sys.argv[2:])
