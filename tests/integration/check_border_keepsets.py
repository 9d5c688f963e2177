#!/usr/bin/env python3
"""check_border_keepsets.py STORE FINEST.ply COARSEST.ply: the border keep-sets are
applied, so the coarsest level keeps fewer vertices on the interior grid lines of the
store's tiling than the finest (a border locked at every level would keep them all).
Prints both counts."""
import json
import sys

from check_watertight import read_ply


def on_lines(verts, t):
    xs = [t["x0"] + c * t["size_x"] for c in range(1, t["cols"])]
    ys = [t["y0"] + r * t["size_y"] for r in range(1, t["rows"])]
    # Grid lines come from one function, so border vertices lie on them to rounding.
    tol = 1e-9 * max(t["size_x"], t["size_y"])
    return sum(1 for x, y, _ in verts if any(abs(x - g) <= tol for g in xs) or any(abs(y - g) <= tol for g in ys))


def main():
    store, fine, coarse = sys.argv[1:4]
    t = json.load(open(store + "/manifest.json"))["tiling"]
    nf = on_lines(read_ply(fine)[0], t)
    nc = on_lines(read_ply(coarse)[0], t)
    print("border vertices: finest", nf, "coarsest", nc)
    assert nf > 0, "no vertex on an interior grid line at the finest level"
    assert nc < nf, "the coarsest level keeps every border vertex: keep-sets not applied"


if __name__ == "__main__":
    main()
