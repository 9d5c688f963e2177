#!/usr/bin/env python3
"""check_height_units.py TNM WORK: a DEM whose band stores decimetres as Int16 with GDAL's
scale 0.1 and offset 100, and one in feet (a VRT with UnitType ft over the metre values
divided by 0.3048), give through `tnm run` the store the metre DEM gives: the finest
level's vertices at the same x, y with the same heights (to the decimetre's rounding, and
to Float32's for feet), and the run says what it applied. Made with GDAL's tools (EHdr
rasters, gdal_translate -a_scale / -a_offset, a VRT for the unit)."""
import json
import math
import os
import shutil
import struct
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from job_util import read_ply  # noqa: E402

TNM, WORK = sys.argv[1], sys.argv[2]
shutil.rmtree(WORK, ignore_errors=True)
os.makedirs(WORK)
os.chdir(WORK)
X0, Y0, COLS, ROWS = 500005.0, 5000005.0, 61, 41


def height(x, y):
    return 812.3 + 0.05 * (x - X0) - 0.03 * (y - Y0) + 6 * math.sin((x - X0) / 50.0) * math.cos((y - Y0) / 35.0)


def ehdr(name, fmt, pixeltype, nbits, value):
    with open(name + ".bil", "wb") as f:
        for r in range(ROWS):
            y = Y0 + (ROWS - 1 - r) * 10
            for c in range(COLS):
                f.write(struct.pack("<" + fmt, value(height(X0 + c * 10, y))))
    with open(name + ".hdr", "w") as f:
        f.write(f"NROWS {ROWS}\nNCOLS {COLS}\nNBANDS 1\nNBITS {nbits}\nPIXELTYPE {pixeltype}\nBYTEORDER I\n"
                f"ULXMAP {X0}\nULYMAP {Y0 + (ROWS - 1) * 10}\nXDIM 10\nYDIM 10\n")


ehdr("m", "f", "FLOAT", 32, lambda h: h)
subprocess.run(["gdal_translate", "-q", "-a_srs", "EPSG:32633", "m.bil", "m.tif"], check=True)
# Decimetres above 100 m: stored = round((h - 100) * 10).
ehdr("dm", "h", "SIGNEDINT", 16, lambda h: int(round((h - 100) * 10)))
subprocess.run(["gdal_translate", "-q", "-a_srs", "EPSG:32633", "-a_scale", "0.1", "-a_offset", "100", "dm.bil",
                "dm.tif"], check=True)
ehdr("ftv", "f", "FLOAT", 32, lambda h: h / 0.3048)
subprocess.run(["gdal_translate", "-q", "-a_srs", "EPSG:32633", "ftv.bil", "ftv.tif"], check=True)
with open("ft.vrt", "w") as f:
    f.write(f"""<VRTDataset rasterXSize="{COLS}" rasterYSize="{ROWS}">
  <SRS>EPSG:32633</SRS>
  <GeoTransform>{X0 - 5}, 10, 0, {Y0 + (ROWS - 1) * 10 + 5}, 0, -10</GeoTransform>
  <VRTRasterBand dataType="Float64" band="1">
    <UnitType>ft</UnitType>
    <SimpleSource><SourceFilename relativeToVRT="1">ftv.tif</SourceFilename><SourceBand>1</SourceBand></SimpleSource>
  </VRTRasterBand>
</VRTDataset>
""")


def run(name, dem):
    with open(name + ".yaml", "w") as f:
        f.write(f"job: {{name: {name}, output: out/{name}}}\ncrs: EPSG:32633\nterrain:\n  - {{path: {dem}}}\n"
                f"levels: {{tolerances: [0.5, 2]}}\n")
    p = subprocess.run([TNM, "run", name + ".yaml"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if p.returncode != 0:
        sys.exit(f"FAIL: {name}: tnm run exited {p.returncode}:\n{p.stdout}")
    info = subprocess.run([TNM, "info", f"out/{name}", "--json"], stdout=subprocess.PIPE, text=True, check=True)
    finest = len(json.loads(info.stdout)["levels"]) - 1
    subprocess.run([TNM, "export", f"out/{name}", "--level", str(finest), "--format", "ply", "-o", f"{name}.ply"],
                   stdout=subprocess.DEVNULL, check=True)
    return p.stdout, sorted(read_ply(f"{name}.ply")[0])


_, ref = run("metres", "m.tif")
failures = 0
for name, dem, tol, said in [("decimetres", "dm.tif", 0.05 + 1e-9, "scale 0.1 and offset 100 applied"),
                             ("feet", "ft.vrt", 1e-3, "converted from 'ft' to metres")]:
    out, pts = run(name, dem)
    problems = []
    if said not in out:
        problems.append(f"the run does not say '{said}'")
    if len(pts) != len(ref):
        problems.append(f"{len(pts)} finest vertices, the metre DEM gives {len(ref)}")
    else:
        worst = max(abs(a[2] - b[2]) for a, b in zip(pts, ref))
        moved = max(max(abs(a[0] - b[0]), abs(a[1] - b[1])) for a, b in zip(pts, ref))
        if moved > 0:
            problems.append(f"vertices moved by {moved} m")
        if not worst <= tol:
            problems.append(f"heights differ by up to {worst} m (allowed {tol})")
        print(f"{'ok  ' if not problems else 'FAIL'} {name}: {len(pts)} vertices, heights within {worst:.3g} m of "
              f"the metre DEM's")
    for p in problems:
        print("     " + p)
    failures += bool(problems)
sys.exit(1 if failures else 0)
