#!/usr/bin/env python3
"""check_nodata_hole.py TNM WORK: the synthetic job with a nodata hole of 120 m radius
(a void, or water left out of a DEM) under a river confluence and a road, three times
wider than the margin the network height sampler reads around its queries. Network
heights inside the hole come from the samples around it (the tile's window, as for any
height the sampler cannot certify from the few posts near its query). The job must
succeed, give byte-identical tiles and borders at 1 and 2 threads, pass `tnm qa`, and in
the finest level every vertex inside the hole is a network vertex whose height lies
between the lowest and highest post on the hole's rim (a linear interpolation of the
samples around it), and no post is there."""
import filecmp
import json
import math
import os
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from job_util import read_ply, run  # noqa: E402

TNM, WORK = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
HERE = os.path.dirname(os.path.abspath(__file__))
X0, Y0 = 500000.0, 5000000.0
HX, HY, HR = 640.0, 430.0, 120.0

shutil.rmtree(WORK, ignore_errors=True)
run("python3", os.path.join(HERE, "synthetic_job.py"), WORK, "--hole", HX, HY, HR, "--output", "out/t1")
run("gdal_translate", "-q", "-a_srs", "EPSG:32633", "-of", "GTiff", os.path.join(WORK, "dem.asc"),
    os.path.join(WORK, "dem.tif"))
cfg = open(os.path.join(WORK, "job.yaml")).read()
open(os.path.join(WORK, "job2.yaml"), "w").write(cfg.replace("output: out/t1", "output: out/t2"))
run(TNM, "run", "job.yaml", "--threads", 1, "--progress", "none", cwd=WORK)
run(TNM, "run", "job2.yaml", "--threads", 2, "--progress", "none", cwd=WORK)
problems = []
s1, s2 = os.path.join(WORK, "out/t1"), os.path.join(WORK, "out/t2")
for sub in ("tiles", "borders"):
    names = sorted(os.listdir(os.path.join(s1, sub)))
    if names != sorted(os.listdir(os.path.join(s2, sub))):
        problems.append("%s differ in names at 1 and 2 threads" % sub)
        continue
    _, diff, err = filecmp.cmpfiles(os.path.join(s1, sub), os.path.join(s2, sub), names, shallow=False)
    if diff or err:
        problems.append("%s differ at 1 and 2 threads: %s" % (sub, diff + err))
qa = subprocess.run([TNM, "qa", s1, "-o", os.path.join(WORK, "qa"), "--no-render"], capture_output=True, text=True)
if not qa.stdout.startswith("PASS"):
    problems.append("tnm qa: " + (qa.stdout.splitlines() or [qa.stderr])[0])

# The rim: the valid posts next to the hole.
rim = []
for line_no, line in enumerate(open(os.path.join(WORK, "dem.asc")).read().splitlines()[6:]):
    y = 5 + (91 - 1 - line_no) * 10.0
    for c, v in enumerate(line.split()):
        x = 5 + c * 10.0
        if v != "-9999" and HR < math.hypot(x - HX, y - HY) <= HR + 15:
            rim.append(float(v))
lo, hi = min(rim), max(rim)
ply = os.path.join(WORK, "finest.ply")
man = json.load(open(os.path.join(s1, "manifest.json")))
run(TNM, "export", s1, "--level", len(man["levels"]) - 1, "--format", "ply", "-o", ply)
V, _ = read_ply(ply)
inner = [(v[0] - X0, v[1] - Y0, v[2]) for v in V if math.hypot(v[0] - X0 - HX, v[1] - Y0 - HY) < HR - 1]
posts = [p for p in inner if (p[0] - 5) % 10 == 0 and (p[1] - 5) % 10 == 0]
if posts:
    problems.append("%d posts inside the nodata hole, e.g. %s" % (len(posts), posts[0]))
if len(inner) < 5:
    problems.append("only %d network vertices inside the hole" % len(inner))
off = [p for p in inner if not (lo - 1e-9 <= p[2] <= hi + 1e-9)]
if off:
    problems.append("%d vertices in the hole outside the rim's heights [%.3f, %.3f], e.g. %s" % (len(off), lo, hi, off[0]))
print("hole: %d network vertices inside, heights %s, rim [%.3f, %.3f]: %s" % (
    len(inner), "[%.3f, %.3f]" % (min(p[2] for p in inner), max(p[2] for p in inner)) if inner else "-", lo, hi,
    "ok" if not problems else "; ".join(problems)))
sys.exit(1 if problems else 0)
