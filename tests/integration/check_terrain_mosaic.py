#!/usr/bin/env python3
"""check_terrain_mosaic.py TNM WORK: the synthetic DEM cut into a west and an east
GeoTIFF, given as two terrain inputs (a mosaic of DEM tiles). Their outlines run through
their outer posts, one post apart, and the networks cross from one to the other. The
job must keep every network (the domain is the inputs' hull, not the first input's
outline, which dropped the east half's rivers, roads and lake without a word): the same
nodes, links and bridges as the whole DEM, the same finest level, `tnm qa` passing and
byte-identical tiles and borders at 1 and 2 threads; `tnm validate` clips them the same
way. An L-shaped mosaic (the south-east
quarter missing) gets a warning from `tnm plan` that the inputs cover only part of the
domain, and `tnm run` stops with exit code 3 where a road crosses the hole."""
import filecmp
import json
import os
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from job_util import run  # noqa: E402

TNM, WORK = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
HERE = os.path.dirname(os.path.abspath(__file__))
shutil.rmtree(WORK, ignore_errors=True)
run("python3", os.path.join(HERE, "synthetic_job.py"), WORK, "--output", "out/whole")
run("gdal_translate", "-q", "-a_srs", "EPSG:32633", "-of", "GTiff", os.path.join(WORK, "dem.asc"),
    os.path.join(WORK, "dem.tif"))
for name, win in (("west", (0, 0, 61, 91)), ("east", (61, 0, 60, 91)), ("northeast", (61, 0, 60, 45))):
    run("gdal_translate", "-q", "-srcwin", *win, os.path.join(WORK, "dem.tif"), os.path.join(WORK, name + ".tif"))
cfg = open(os.path.join(WORK, "job.yaml")).read()
assert "terrain: [{path: dem.tif}]" in cfg, cfg


def job(name, terrain):
    text = cfg.replace("terrain: [{path: dem.tif}]", "terrain: [%s]" % ", ".join("{path: %s.tif}" % t for t in terrain))
    open(os.path.join(WORK, name + ".yaml"), "w").write(text.replace("output: out/whole", "output: out/" + name))
    return name + ".yaml"


problems = []
logs = {}
for name, terrain, threads in (("whole", ["dem"], 1), ("mosaic1", ["west", "east"], 1), ("mosaic2", ["west", "east"], 2)):
    logs[name] = run(TNM, "run", job(name, terrain), "--threads", threads, "--progress", "none", cwd=WORK)
out = lambda name: os.path.join(WORK, "out", name)
summary = lambda name: json.load(open(os.path.join(out(name), "manifest.json")))["summary"]
for key in ("nodes", "links", "bridges", "samples"):
    if summary("mosaic1")[key] != summary("whole")[key]:
        problems.append("%s: %s in the mosaic, %s in the whole DEM" % (key, summary("mosaic1")[key], summary("whole")[key]))
if "reaches the terrain domain" in logs["mosaic1"]:
    problems.append("a network layer fell outside the mosaic's domain")
validate = subprocess.run([TNM, "validate", "mosaic1.yaml"], capture_output=True, text=True, cwd=WORK)
if validate.returncode != 0 or "reaches the terrain domain" in validate.stdout + validate.stderr:
    problems.append("tnm validate clips the mosaic's networks otherwise than tnm run: " + validate.stderr[-300:])
finest = lambda name: json.load(open(os.path.join(out(name), "manifest.json")))["levels"][-1]
if finest("mosaic1").get("triangles") != finest("whole").get("triangles"):
    problems.append("finest level: %s triangles in the mosaic, %s in the whole DEM"
                    % (finest("mosaic1").get("triangles"), finest("whole").get("triangles")))
for sub in ("tiles", "borders"):
    names = sorted(os.listdir(os.path.join(out("mosaic1"), sub)))
    _, diff, err = filecmp.cmpfiles(os.path.join(out("mosaic1"), sub), os.path.join(out("mosaic2"), sub), names,
                                    shallow=False)
    if diff or err:
        problems.append("%s differ at 1 and 2 threads: %s" % (sub, diff + err))
qa = subprocess.run([TNM, "qa", out("mosaic1"), "-o", os.path.join(WORK, "qa"), "--no-render"], capture_output=True,
                    text=True)
if not qa.stdout.startswith("PASS"):
    problems.append("tnm qa: " + (qa.stdout.splitlines() or [qa.stderr])[0])

lshape = job("lshape", ["west", "northeast"])
plan = subprocess.run([TNM, "plan", lshape], capture_output=True, text=True, cwd=WORK)
if "cover about" not in plan.stdout + plan.stderr:
    problems.append("tnm plan: no warning that the L-shaped mosaic covers part of its domain")
r = subprocess.run([TNM, "run", lshape, "--progress", "none"], capture_output=True, text=True, cwd=WORK)
if r.returncode != 3 or "no valid sample" not in r.stderr:
    problems.append("the L-shaped mosaic: exit %d (expected 3, no valid sample): %s" % (r.returncode, r.stderr[-300:]))
print("mosaic: %d nodes, %d links, %d bridges: %s" % (summary("mosaic1")["nodes"], summary("mosaic1")["links"],
      summary("mosaic1")["bridges"], "ok" if not problems else "; ".join(problems)))
sys.exit(1 if problems else 0)
