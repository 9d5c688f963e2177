#!/usr/bin/env python3
"""check_bad_data.py TNM WORK: the bad-data policy, table-driven (DESIGN.md section 7).
Each case writes a small job whose input has one fault (CSV and GeoPackage made with
GDAL's tools, rasters through EHdr), then runs it twice:
  - with on_bad_sample / on_bad_feature: fail -> exit 3, the message names the file and
    the feature id (or the post / position);
  - with skip -> exit 0, and STORE/qa/input.json lists the skipped item (reason, input
    or network, feature id, count, position).
The DEM is 41 x 31 posts of 10 m from (500005, 5000005), EPSG:32633; networks lie on it."""
import json
import math
import os
import re
import shutil
import struct
import subprocess
import sys

TNM, WORK = sys.argv[1], sys.argv[2]
shutil.rmtree(WORK, ignore_errors=True)
os.makedirs(WORK)
os.chdir(WORK)
X0, Y0, COLS, ROWS = 500005.0, 5000005.0, 41, 31


def height(x, y):
    return 300 + 0.04 * (x - X0) + 0.02 * (y - Y0) + 4 * math.sin((x - X0) / 40.0) * math.cos((y - Y0) / 30.0)


def raster(name, faults=None):
    """A Float32 GeoTIFF of the DEM; faults: {(col, row): value} (row 0 = north)."""
    faults = faults or {}
    with open(name + ".bil", "wb") as f:
        for r in range(ROWS):
            y = Y0 + (ROWS - 1 - r) * 10
            for c in range(COLS):
                f.write(struct.pack("<f", faults.get((c, r), height(X0 + c * 10, y))))
    with open(name + ".hdr", "w") as f:
        f.write(f"NROWS {ROWS}\nNCOLS {COLS}\nNBANDS 1\nNBITS 32\nPIXELTYPE FLOAT\nBYTEORDER I\n"
                f"ULXMAP {X0}\nULYMAP {Y0 + (ROWS - 1) * 10}\nXDIM 10\nYDIM 10\n")
    subprocess.run(["gdal_translate", "-q", "-a_srs", "EPSG:32633", "-of", "GTiff", name + ".bil", name + ".tif"],
                   check=True)
    return name + ".tif"


def points_csv(name, extra):
    """Scattered points (x, y, z columns) on the DEM, then the `extra` rows (fid = row number)."""
    rows = []
    for j in range(12):
        for i in range(16):
            x = X0 + 5 + i * 25 + (7 * j) % 5
            y = Y0 + 5 + j * 25 + (3 * i) % 5
            rows.append((x, y, "%.3f" % height(x, y)))
    rows += extra
    with open(name + ".csv", "w") as f:
        f.write("x,y,z\n")
        for x, y, z in rows:
            f.write(f"{x},{y},{z}\n")
    return name + ".csv", len(rows) - len(extra)


def to_gpkg(src, dst, layer, *opts):
    subprocess.run(["ogr2ogr", "-q", "-f", "GPKG", dst, src, "-nln", layer, "-a_srs", "EPSG:32633", *opts],
                   check=True)
    return dst


def geojson(name, feats):
    crs = '"crs":{"type":"name","properties":{"name":"urn:ogc:def:crs:EPSG::32633"}}'
    with open(name, "w") as f:
        f.write('{"type":"FeatureCollection",%s,"features":[%s]}' % (crs, ",".join(feats)))
    return name


def feat(fid, geom, props="{}"):
    return '{"type":"Feature","id":%d,"properties":%s,"geometry":%s}' % (fid, props, geom)


def line(pts):
    return '{"type":"LineString","coordinates":%s}' % [[X0 + x, Y0 + y] for x, y in pts]


def poly(pts):
    return '{"type":"Polygon","coordinates":[%s]}' % [[X0 + x, Y0 + y] for x, y in pts]


GOOD_RIVER = feat(1, line([(20, 250), (150, 160), (380, 40)]))


def network_gpkg(name, layer, bad_feature, good=GOOD_RIVER):
    src = geojson(name + ".geojson", [good, bad_feature])
    return to_gpkg(src, name + ".gpkg", layer, "-preserve_fid")


def network_csv(name, rows):
    """A CSV network with a WKT column (fid = row number, from 1)."""
    with open(name + ".csv", "w") as f:
        f.write("name,WKT\n")
        for n, wkt in rows:
            f.write(f'{n},"{wkt}"\n')
    return name + ".csv"


def job(name, terrain, networks="", rules=""):
    with open(name + ".yaml", "w") as f:
        f.write(f"job: {{name: {name}, output: out/{name}}}\ncrs: EPSG:32633\nterrain:\n  - {terrain}\n")
        if networks:
            f.write("networks:\n" + "".join(f"  - {n}\n" for n in networks))
        f.write(f"levels: {{tolerances: [0.5, 2]}}\nrules: {{snap: 2{rules}}}\n")
    return name + ".yaml"


cases = []  # (name, kind, yaml_fail, yaml_skip, fail_regex, check_skip)


def sample_case(name, terrain_fail, terrain_skip, regex, reason, inp, count=1, at=None, rules=""):
    cases.append((name, job(name + "_fail", terrain_fail, rules=", on_bad_sample: fail" + rules),
                  job(name + "_skip", terrain_skip, rules=", on_bad_sample: skip" + rules), regex,
                  ("sample", reason, inp, count, at)))


def feature_case(name, net_fail, net_skip, regex, network, fid, reason, at=None, rules=""):
    dem = "{path: dem.tif}"
    cases.append((name, job(name + "_fail", dem, [net_fail], ", on_bad_feature: fail" + rules),
                  job(name + "_skip", dem, [net_skip], ", on_bad_feature: skip" + rules), regex,
                  ("feature", reason, network, fid, at)))


raster("dem")
# --- terrain samples ---------------------------------------------------------------
t = raster("nan_post", {(7, 5): float("nan")})
sample_case("raster_nan", f"{{path: {t}}}", f"{{path: {t}}}", r"nan_post\.tif: invalid height nan at column 7, row 5",
            "invalid height", t, at=(X0 + 70, Y0 + 250))
t = raster("inf_post", {(3, 20): float("inf")})
sample_case("raster_inf", f"{{path: {t}}}", f"{{path: {t}}}", r"inf_post\.tif: invalid height inf at column 3, row 20",
            "invalid height", t, at=(X0 + 30, Y0 + 100))
t = raster("void_post", {(10, 10): -32768.0})
sample_case("raster_undeclared_nodata", f"{{path: {t}}}", f"{{path: {t}}}",
            r"void_post\.tif: height -32768 at \(500105, 5000205\) is outside rules\.outliers \[-11000, 9000\]",
            "outside rules.outliers", t, at=(X0 + 100, Y0 + 200))
t = raster("low_post", {(20, 15): -600.0})
sample_case("raster_outlier_custom_range", f"{{path: {t}}}", f"{{path: {t}}}",
            r"low_post\.tif: height -600 at .* outside rules\.outliers \[-500, 9000\]", "outside rules.outliers [-500",
            t, at=(X0 + 200, Y0 + 150), rules=", outliers: {min_z: -500, max_z: 9000}")
pts = "kind: points, z_field: z, crs: EPSG:32633"
c, n = points_csv("csv_nan", [(X0 + 101, Y0 + 101, "nan")])
sample_case("csv_nan", f"{{path: {c}, {pts}}}", f"{{path: {c}, {pts}}}", rf"csv_nan\.csv:csv_nan fid {n + 1}: invalid height nan",
            "invalid height", c, at=(X0 + 101, Y0 + 101))
c, n = points_csv("csv_inf", [(X0 + 201, Y0 + 51, "-inf")])
sample_case("csv_inf", f"{{path: {c}, {pts}}}", f"{{path: {c}, {pts}}}", rf"csv_inf\.csv:csv_inf fid {n + 1}: invalid height -inf",
            "invalid height", c, at=(X0 + 201, Y0 + 51))
c, n = points_csv("csv_null", [(X0 + 151, Y0 + 151, "")])
sample_case("csv_null_height", f"{{path: {c}, {pts}}}", f"{{path: {c}, {pts}}}",
            rf"csv_null\.csv:csv_null fid {n + 1}: z_field 'z' is null", "invalid height", c, at=(X0 + 151, Y0 + 151))
c, n = points_csv("csv_high", [(X0 + 61, Y0 + 61, "12000")])
sample_case("csv_outlier", f"{{path: {c}, {pts}}}", f"{{path: {c}, {pts}}}",
            r"csv_high\.csv: height 12000 at \(500066, 5000066\) is outside rules\.outliers", "outside rules.outliers", c,
            at=(X0 + 61, Y0 + 61))
c, n = points_csv("csv_dup", [(X0 + 131, Y0 + 131, "310"), (X0 + 131, Y0 + 131, "330")])
sample_case("csv_duplicate_conflict", f"{{path: {c}, {pts}}}", f"{{path: {c}, {pts}}}",
            rf"csv_dup\.csv:csv_dup fid {n + 2}: duplicate x,y \(500136, 5000136\) of fid {n + 1} with another height",
            "duplicate x,y", c, at=(X0 + 131, Y0 + 131))
c, n = points_csv("gpkg_null_src", [(X0 + 171, Y0 + 21, "")])
g = to_gpkg(c, "gpkg_null.gpkg", "pts", "-oo", "X_POSSIBLE_NAMES=x", "-oo", "Y_POSSIBLE_NAMES=y",
            "-oo", "AUTODETECT_TYPE=YES")
sample_case("gpkg_null_height", f"{{path: {g}, kind: points, z_field: z}}", f"{{path: {g}, kind: points, z_field: z}}",
            rf"gpkg_null\.gpkg:pts fid {n + 1}: z_field 'z' is null", "invalid height", g, at=(X0 + 171, Y0 + 21))
c, n = points_csv("gpkg_inf_src", [(X0 + 41, Y0 + 211, "333")])
g = to_gpkg(c, "gpkg_inf.gpkg", "pts", "-oo", "X_POSSIBLE_NAMES=x", "-oo", "Y_POSSIBLE_NAMES=y",
            "-oo", "AUTODETECT_TYPE=YES")
subprocess.run(["ogrinfo", "-q", g, "-sql", f"UPDATE pts SET z = 9e999 WHERE fid = {n + 1}"], check=True,
               stdout=subprocess.DEVNULL)
sample_case("gpkg_inf_height", f"{{path: {g}, kind: points, z_field: z}}", f"{{path: {g}, kind: points, z_field: z}}",
            rf"gpkg_inf\.gpkg:pts fid {n + 1}: invalid height inf", "invalid height", g, at=(X0 + 41, Y0 + 211))
c, n = points_csv("gpkg_dup_src", [(X0 + 91, Y0 + 191, "301"), (X0 + 91, Y0 + 191, "302.5")])
g = to_gpkg(c, "gpkg_dup.gpkg", "pts", "-oo", "X_POSSIBLE_NAMES=x", "-oo", "Y_POSSIBLE_NAMES=y",
            "-oo", "AUTODETECT_TYPE=YES")
sample_case("gpkg_duplicate_conflict", f"{{path: {g}, kind: points, z_field: z}}",
            f"{{path: {g}, kind: points, z_field: z}}", rf"gpkg_dup\.gpkg:pts fid {n + 2}: duplicate x,y",
            "duplicate x,y", g, at=(X0 + 91, Y0 + 191))
# --- network features ----------------------------------------------------------------
riv = "class: river, z: sample"
g = network_gpkg("self_x", "rivers", feat(3, line([(100, 100), (200, 200), (200, 100), (100, 200)])))
feature_case("gpkg_self_intersecting", f"{{name: rivers, path: {g}, {riv}}}", f"{{name: rivers, path: {g}, {riv}}}",
             r"self_x\.gpkg:rivers fid 3: self-intersecting link at \(500155, 5000155\)", "rivers", 3,
             "self-intersecting", at=(X0 + 150, Y0 + 150))
g = network_gpkg("zero_len", "rivers", feat(4, line([(120, 130), (120, 130)])))
feature_case("gpkg_zero_length", f"{{name: rivers, path: {g}, {riv}}}", f"{{name: rivers, path: {g}, {riv}}}",
             r"zero_len\.gpkg:rivers fid 4: zero-length link", "rivers", 4, "zero-length", at=(X0 + 120, Y0 + 130))
g = network_gpkg("short", "rivers", feat(5, line([(220, 130), (221, 130)])))
feature_case("gpkg_shorter_than_snap", f"{{name: rivers, path: {g}, {riv}}}", f"{{name: rivers, path: {g}, {riv}}}",
             r"short\.gpkg:rivers fid 5: link of length 1 m .* shorter than rules\.snap \(2 m\)", "rivers", 5,
             "shorter than rules.snap", at=(X0 + 220, Y0 + 130))
g = network_gpkg("empty_geom", "rivers", feat(6, "null"))
feature_case("gpkg_null_geometry", f"{{name: rivers, path: {g}, {riv}}}", f"{{name: rivers, path: {g}, {riv}}}",
             r"empty_geom\.gpkg:rivers fid 6: no geometry", "rivers", 6, "no geometry")
lake = "class: lake, z: sample"
good_lake = feat(1, poly([(250, 200), (300, 200), (300, 250), (250, 250), (250, 200)]))
g = network_gpkg("unclosed", "lakes", feat(7, line([(50, 50), (100, 50), (100, 100)])), good=good_lake)
feature_case("gpkg_unclosed_lake", f"{{name: lakes, path: {g}, {lake}}}", f"{{name: lakes, path: {g}, {lake}}}",
             r"unclosed\.gpkg:lakes fid 7: unclosed lake", "lakes", 7, "unclosed lake", at=(X0 + 100, Y0 + 100))
g = network_gpkg("bowtie", "lakes", feat(8, poly([(50, 50), (120, 120), (120, 50), (50, 120), (50, 50)])),
                 good=good_lake)
feature_case("gpkg_self_intersecting_lake", f"{{name: lakes, path: {g}, {lake}}}",
             f"{{name: lakes, path: {g}, {lake}}}", r"bowtie\.gpkg:lakes fid 8: self-intersecting link", "lakes", 8,
             "self-intersecting", at=(X0 + 85, Y0 + 85))
hoh = "class: lake, z: attribute, z_field: hoh"
good_lake_hoh = feat(1, poly([(250, 200), (300, 200), (300, 250), (250, 250), (250, 200)]), '{"hoh": 320.5}')
bad_lake = poly([(50, 50), (120, 50), (120, 120), (50, 120), (50, 50)])
g = network_gpkg("lake_hoh", "lakes", feat(9, bad_lake, '{"hoh": 99999.5}'), good=good_lake_hoh)
feature_case("gpkg_lake_level_outlier", f"{{name: lakes, path: {g}, {hoh}}}", f"{{name: lakes, path: {g}, {hoh}}}",
             r"lake_hoh\.gpkg:lakes fid 9: height 99999\.5 at .* outside rules\.outliers", "lakes", 9,
             "outside rules.outliers", at=(X0 + 50, Y0 + 50))
g = network_gpkg("lake_inf", "lakes", feat(9, bad_lake, '{"hoh": 321.5}'), good=good_lake_hoh)
subprocess.run(["ogrinfo", "-q", g, "-sql", "UPDATE lakes SET hoh = 9e999 WHERE fid = 9"], check=True,
               stdout=subprocess.DEVNULL)
feature_case("gpkg_lake_level_infinite", f"{{name: lakes, path: {g}, {hoh}}}", f"{{name: lakes, path: {g}, {hoh}}}",
             r"lake_inf\.gpkg:lakes fid 9: non-finite height inf", "lakes", 9, "non-finite height")
road = "class: road, z: sample, crs: EPSG:32633"
c = network_csv("roads_x", [("good", f"LINESTRING ({X0 + 10} {Y0 + 10},{X0 + 300} {Y0 + 60})"),
                            ("bad", f"LINESTRING ({X0 + 100} {Y0 + 150},{X0 + 200} {Y0 + 250},"
                                    f"{X0 + 200} {Y0 + 150},{X0 + 100} {Y0 + 250})")])
feature_case("csv_self_intersecting", f"{{name: roads, path: {c}, {road}}}", f"{{name: roads, path: {c}, {road}}}",
             r"roads_x\.csv:roads_x fid 2: self-intersecting link", "roads", 2, "self-intersecting",
             at=(X0 + 150, Y0 + 200))
c = network_csv("roads_short", [("good", f"LINESTRING ({X0 + 10} {Y0 + 10},{X0 + 300} {Y0 + 60})"),
                                ("bad", f"LINESTRING ({X0 + 150} {Y0 + 150},{X0 + 150.5} {Y0 + 151})")])
feature_case("csv_shorter_than_snap", f"{{name: roads, path: {c}, {road}}}", f"{{name: roads, path: {c}, {road}}}",
             r"roads_short\.csv:roads_short fid 2: link of length 1\.1\d* m", "roads", 2, "shorter than rules.snap",
             at=(X0 + 150, Y0 + 150))
c = network_csv("roads_empty", [("good", f"LINESTRING ({X0 + 10} {Y0 + 10},{X0 + 300} {Y0 + 60})"),
                                ("bad", "LINESTRING EMPTY")])
feature_case("csv_empty_geometry", f"{{name: roads, path: {c}, {road}}}", f"{{name: roads, path: {c}, {road}}}",
             r"roads_empty\.csv:roads_empty fid 2: (empty geometry|no geometry)", "roads", 2, "geometry")
c = network_csv("lakes_open", [("bad", f"LINESTRING ({X0 + 50} {Y0 + 50},{X0 + 100} {Y0 + 50},{X0 + 100} {Y0 + 100})")])
feature_case("csv_unclosed_lake", f"{{name: lakes, path: {c}, class: lake, crs: EPSG:32633}}",
             f"{{name: lakes, path: {c}, class: lake, crs: EPSG:32633}}", r"lakes_open\.csv:lakes_open fid 1: unclosed lake",
             "lakes", 1, "unclosed lake", at=(X0 + 100, Y0 + 100))


def run(cfg):
    p = subprocess.run([TNM, "run", cfg], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    return p.returncode, p.stdout


def near(a, b):
    return a is not None and b is not None and abs(a[0] - b[0]) < 1e-6 and abs(a[1] - b[1]) < 1e-6


failures = 0
for name, yaml_fail, yaml_skip, regex, (kind, reason, who, n, at) in cases:
    problems = []
    rc, out = run(yaml_fail)
    if rc != 3:
        problems.append(f"fail: exit {rc}, expected 3")
    if not re.search(regex, out):
        problems.append(f"fail: output does not match /{regex}/")
    rc2, out2 = run(yaml_skip)
    store = "out/" + yaml_skip[:-5]
    listed = None
    if rc2 != 0:
        problems.append(f"skip: exit {rc2}, expected 0")
    else:
        qa = json.load(open(os.path.join(store, "qa", "input.json")))
        if kind == "sample":
            for g in qa["samples"]["skipped"]:
                if reason in g["reason"] and g["input"].endswith(who) and g["count"] == n:
                    listed = g
            if listed and at and not near((listed["first"]["x"], listed["first"]["y"]), at):
                problems.append(f"skip: first at {listed['first']}, expected {at}")
            if qa["samples"]["read"] <= 0:
                problems.append("skip: samples.read is 0")
        else:
            for f in qa["features"]:
                if reason in f["reason"] and f["network"] == who and f["feature"] == n:
                    listed = f
            if listed and at and not near((listed["x"], listed["y"]), at):
                problems.append(f"skip: at ({listed['x']}, {listed['y']}), expected {at}")
        if not listed:
            problems.append(f"skip: qa/input.json does not list {kind} {who} {n} '{reason}': {json.dumps(qa)}")
    status = "ok  " if not problems else "FAIL"
    print(f"{status} {name}: fail -> exit {rc}; skip -> exit {rc2}, listed: {json.dumps(listed)}")
    for p in problems:
        print("     " + p)
    if problems:
        print("     fail output: " + out.strip().splitlines()[-1] if out.strip() else "")
        print("     skip output: " + "\n     ".join(out2.strip().splitlines()[-3:]))
        failures += 1
print(f"{len(cases)} bad-data cases, {failures} failed")
sys.exit(1 if failures else 0)
