#!/usr/bin/env python3
"""check_watertight.py PLY MINX MINY MAXX MAXY [STORE]: a merged level (binary PLY from
tnm export) is watertight: every undirected edge has at most two triangles, and every
boundary edge lies on the domain's outer boundary (the given box). With STORE (a tiled
store whose domain need not be a box), a boundary edge is a crack when both its ends
lie on one interior grid line of the store's tiling instead. Prints counts."""
import struct
import sys
from collections import Counter


def read_ply(path):
    with open(path, "rb") as f:
        header = []
        while True:
            line = f.readline().decode("ascii").strip()
            header.append(line)
            if line == "end_header":
                break
        nv = next(int(l.split()[2]) for l in header if l.startswith("element vertex"))
        nf = next(int(l.split()[2]) for l in header if l.startswith("element face"))
        verts = [struct.unpack("<3d", f.read(24)) for _ in range(nv)]
        faces = []
        for _ in range(nf):
            (n,) = struct.unpack("<B", f.read(1))
            faces.append(struct.unpack("<%dI" % n, f.read(4 * n)))
    return verts, faces


def main():
    path = sys.argv[1]
    minx, miny, maxx, maxy = map(float, sys.argv[2:6])
    verts, faces = read_ply(path)
    assert len(set(verts)) == len(verts), "duplicate vertex coordinates after welding"
    edges = Counter()
    for f in faces:
        for i in range(3):
            a, b = f[i], f[(i + 1) % 3]
            edges[(min(a, b), max(a, b))] += 1
    bad = [e for e, n in edges.items() if n > 2]
    tol = 1e-6 * max(maxx - minx, maxy - miny)

    def on_outer(p):
        return abs(p[0] - minx) <= tol or abs(p[0] - maxx) <= tol or abs(p[1] - miny) <= tol or abs(p[1] - maxy) <= tol

    if len(sys.argv) > 6:
        import json
        t = json.load(open(sys.argv[6] + "/manifest.json"))["tiling"]
        xl = [t["x0"] + c * t["size_x"] for c in range(1, t["cols"])]
        yl = [t["y0"] + r * t["size_y"] for r in range(1, t["rows"])]

        def on_line(p, q):
            return any(p[0] == x and q[0] == x for x in xl) or any(p[1] == y and q[1] == y for y in yl)

        inner = [e for e, n in edges.items() if n == 1 and on_line(verts[e[0]], verts[e[1]])]
    else:
        inner = [e for e, n in edges.items() if n == 1 and not (on_outer(verts[e[0]]) and on_outer(verts[e[1]]))]
    print("vertices %d triangles %d non-manifold %d inner boundary edges %d" % (len(verts), len(faces), len(bad), len(inner)))
    for e in inner[:5]:
        print("  crack edge", verts[e[0]], verts[e[1]])
    sys.exit(1 if bad or inner else 0)


if __name__ == "__main__":
    main()
