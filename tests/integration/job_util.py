"""Helpers of the Python integration checks: running a command, reading a PLY export,
point-in-ring and distance-to-ring for closed rings (last point == first)."""
import math
import re
import struct
import subprocess
import sys


def run(*args, **kw):
    """Runs a command; exits with its output when it fails."""
    r = subprocess.run([str(a) for a in args], capture_output=True, text=True, **kw)
    if r.returncode != 0:
        sys.exit("FAILED (%d): %s\n%s%s" % (r.returncode, " ".join(map(str, args)), r.stdout[-2000:], r.stderr[-2000:]))
    return r.stdout


def read_ply(path):
    """Vertices (x, y, z) and faces of a binary little-endian PLY written by tnm export."""
    b = open(path, "rb").read()
    h = b.index(b"end_header\n") + len(b"end_header\n")
    hdr = b[:h].decode()
    assert "binary_little_endian" in hdr and "double x" in hdr, hdr
    nv = int(re.search(r"element vertex (\d+)", hdr).group(1))
    nf = int(re.search(r"element face (\d+)", hdr).group(1))
    V = [struct.unpack_from("<3d", b, h + 24 * i) for i in range(nv)]
    off, F = h + 24 * nv, []
    for _ in range(nf):
        n = b[off]
        F.append(struct.unpack_from("<%dI" % n, b, off + 1))
        off += 1 + 4 * n
    return V, F


def inside(x, y, ring):
    c = False
    for (x1, y1), (x2, y2) in zip(ring[:-1], ring[1:]):
        if (y1 > y) != (y2 > y) and x < (x2 - x1) * (y - y1) / (y2 - y1) + x1:
            c = not c
    return c


def dist_to_ring(x, y, ring):
    best = float("inf")
    for (x1, y1), (x2, y2) in zip(ring[:-1], ring[1:]):
        dx, dy = x2 - x1, y2 - y1
        t = max(0.0, min(1.0, ((x - x1) * dx + (y - y1) * dy) / (dx * dx + dy * dy)))
        best = min(best, math.hypot(x - x1 - t * dx, y - y1 - t * dy))
    return best
