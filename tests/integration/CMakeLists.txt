# CLI integration tests: the tnm binary on the real data in ../shared/data and on
# small inputs written by make_inputs.sh with GDAL's tools.
set(WORK ${CMAKE_CURRENT_BINARY_DIR}/work)
set(HERE ${CMAKE_CURRENT_SOURCE_DIR})

add_test(NAME cli.make_inputs COMMAND bash ${HERE}/make_inputs.sh ${WORK} ${TNM_SHARED_DATA})
set_tests_properties(cli.make_inputs PROPERTIES FIXTURES_SETUP cli_inputs LABELS integration)

# tnm_cli_case(NAME EXIT REGEX ARGS...): `tnm ARGS...` run in WORK exits with EXIT and
# prints something matching REGEX.
function(tnm_cli_case name exit regex)
  add_test(NAME cli.${name} COMMAND bash ${HERE}/expect.sh ${exit} "${regex}" $<TARGET_FILE:tnm> ${ARGN}
           WORKING_DIRECTORY ${WORK})
  set_tests_properties(cli.${name} PROPERTIES FIXTURES_REQUIRED cli_inputs LABELS integration)
endfunction()

tnm_cli_case(good_run 0 "store written to" run good.yaml)
tnm_cli_case(usage_no_command 2 "" )
tnm_cli_case(usage_bad_option 2 "" run good.yaml --frobnicate)
tnm_cli_case(unknown_key 2 "unknown_key.yaml:[0-9]+:[0-9]+: colour" run unknown_key.yaml)
tnm_cli_case(missing_file 2 "terrain\\[0\\]\\.path.*missing\\.tif" run missing_file.yaml)
tnm_cli_case(missing_layer 3 "layer 'nope' not found" run missing_layer.yaml)
tnm_cli_case(raster_without_crs 3 "nocrs\\.tif.*no CRS" run nocrs.yaml)
tnm_cli_case(all_nodata 3 "nodata\\.tif.*(nodata|no valid sample)" run nodata.yaml)
tnm_cli_case(all_nodata_without_networks 3 "nodata\\.tif: no valid sample in the domain \\(all nodata\\)" run nodata_only.yaml)
tnm_cli_case(unclosed_lake 3 "unclosed_lake\\.geojson.*7.*(unclosed|not closed)" run unclosed_lake.yaml)
tnm_cli_case(zero_length_link 3 "zero_length\\.geojson.*5.*zero-length" run zero_length.yaml)
tnm_cli_case(self_intersecting_link 3 "self_intersecting\\.geojson.*9.*self-intersect" run self_intersecting.yaml)
# A line that returns along itself (A -> B -> A) overlaps itself (it was kept as A -> B).
tnm_cli_case(returning_line 3 "returning_line\\.geojson.*fid 4: self-intersecting link at .*returns along itself" run returning_line.yaml)
tnm_cli_case(info_not_a_store 1 "not a tnm store" info ${WORK})
set_tests_properties(cli.good_run PROPERTIES FIXTURES_SETUP good_store)
tnm_cli_case(good_info 0 "level" info out/good)
tnm_cli_case(good_export_ply 0 "exported level" export out/good --level 3 --format ply -o good.ply)
tnm_cli_case(good_export_bad_level 2 "--level" export out/good --level 9 --format ply -o x.ply)
set_tests_properties(cli.good_info cli.good_export_ply cli.good_export_bad_level PROPERTIES
                     FIXTURES_REQUIRED "cli_inputs;good_store")

# Nothing half-written: a failed run leaves no tile file and no manifest.
add_test(NAME cli.failed_run_leaves_nothing
         COMMAND bash -c "! test -e out/self_intersecting/manifest.json && ! ls out/self_intersecting/tiles/*.tnt 2>/dev/null"
         WORKING_DIRECTORY ${WORK})
set_tests_properties(cli.failed_run_leaves_nothing PROPERTIES DEPENDS cli.self_intersecting_link
                     FIXTURES_REQUIRED cli_inputs LABELS integration)

# The README's demo job exactly as shipped (configs/demo.yaml, output in out/demo).
add_test(NAME cli.demo_as_shipped COMMAND $<TARGET_FILE:tnm> run configs/demo.yaml WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.demo_as_shipped PROPERTIES LABELS integration)

add_test(NAME cli.demo_checks COMMAND bash ${HERE}/check_demo.sh $<TARGET_FILE:tnm> ${WORK})
set_tests_properties(cli.demo_checks PROPERTIES FIXTURES_REQUIRED cli_inputs LABELS integration RUN_SERIAL TRUE)

# Tiled jobs (2x2 and 4x3 tiles): watertight at every level, max error within the
# tolerance, byte-identical output for 1 and 2 threads and for shards + finalize.
add_test(NAME cli.tiled_checks COMMAND bash ${HERE}/check_tiled.sh $<TARGET_FILE:tnm> ${CMAKE_CURRENT_BINARY_DIR}/tiled)
set_tests_properties(cli.tiled_checks PROPERTIES LABELS integration RUN_SERIAL TRUE)

# Resume and incremental update: --resume rebuilds exactly the tiles and borders whose
# inputs changed (DEM edits, a feature edit, a config change) and the store then equals a
# fresh run byte for byte.
add_test(NAME cli.resume_checks COMMAND bash ${HERE}/check_resume.sh $<TARGET_FILE:tnm> ${CMAKE_CURRENT_BINARY_DIR}/resume)
set_tests_properties(cli.resume_checks PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 300)

# Crash safety: 20 SIGKILLs at random times, every file valid after each, and the
# resumed store equal to an uninterrupted run's.
add_test(NAME cli.crash_checks COMMAND bash ${HERE}/check_crash.sh $<TARGET_FILE:tnm> ${CMAKE_CURRENT_BINARY_DIR}/crash)
set_tests_properties(cli.crash_checks PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 300)

# Write faults (a file in the store's path, a directory in a tile's place, a full disk):
# the tile fails with a clear message, the previous state stays, --resume finishes.
add_test(NAME cli.write_fault_checks
         COMMAND bash ${HERE}/check_write_faults.sh $<TARGET_FILE:tnm> ${CMAKE_CURRENT_BINARY_DIR}/write_faults)
set_tests_properties(cli.write_fault_checks PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 300)

# The bad-data policy, table-driven over 24 broken inputs (CSV, GeoPackage, GeoTIFF):
# exit 3 naming the file and feature id with fail, exit 0 and the item listed in
# qa/input.json with skip.
add_test(NAME cli.bad_data_checks COMMAND python3 ${HERE}/check_bad_data.py $<TARGET_FILE:tnm> ${CMAKE_CURRENT_BINARY_DIR}/bad_data)
set_tests_properties(cli.bad_data_checks PROPERTIES LABELS integration TIMEOUT 300)

# glb and 3D Tiles exports of the demo store (tests/integration/check_export3d.sh):
# the Khronos glTF validator on every glb, and the tileset in CesiumJS in headless
# Chromium. npm modules (tests/browser/package.json) go into build/npm; no npm, node
# or chromium is a failure, not a skip.
set(NPM_DIR ${PROJECT_BINARY_DIR}/npm)
set(EXPORT3D ${CMAKE_CURRENT_BINARY_DIR}/export3d)
add_test(NAME export3d.npm_setup COMMAND bash ${PROJECT_SOURCE_DIR}/tests/browser/npm_setup.sh ${NPM_DIR})
set_tests_properties(export3d.npm_setup PROPERTIES FIXTURES_SETUP npm_modules LABELS integration TIMEOUT 600)
foreach(mode store glb cesium)
  add_test(NAME cli.export3d_${mode}
           COMMAND bash ${HERE}/check_export3d.sh ${mode} $<TARGET_FILE:tnm> ${EXPORT3D} ${NPM_DIR} ${TNM_SHARED_DATA})
  set_tests_properties(cli.export3d_${mode} PROPERTIES LABELS integration TIMEOUT 120)
endforeach()
set_tests_properties(cli.export3d_store PROPERTIES FIXTURES_SETUP export3d_store)
set_tests_properties(cli.export3d_glb cli.export3d_cesium PROPERTIES FIXTURES_REQUIRED "export3d_store;npm_modules")
# The browser test reuses the glb test's tileset; it renders with SwiftShader on the CPU.
set_tests_properties(cli.export3d_cesium PROPERTIES DEPENDS cli.export3d_glb RUN_SERIAL TRUE)

# `tnm qa` and `tnm render` on the demo (PASS, exit codes, PNG sizes and pixel statistics),
# then report.html in headless Chromium (no console errors, screenshot not blank).
add_test(NAME cli.qa_checks COMMAND bash ${HERE}/check_qa.sh $<TARGET_FILE:tnm> ${CMAKE_CURRENT_BINARY_DIR}/qa
         ${TNM_SHARED_DATA} ${PROJECT_SOURCE_DIR}/configs)
set_tests_properties(cli.qa_checks PROPERTIES LABELS integration FIXTURES_SETUP qa_report)
add_test(NAME cli.qa_html COMMAND bash ${HERE}/check_qa_html.sh ${CMAKE_CURRENT_BINARY_DIR}/qa)
set_tests_properties(cli.qa_html PROPERTIES LABELS integration FIXTURES_REQUIRED qa_report)
# Exports of the demo store (5 x 2 tiles): AOI clips watertight, exact and on the
# surface, per-tile vertex counts, every format read back by GDAL's tools or Python,
# --crs, network graph counts, bad requests.
add_test(NAME cli.export_checks COMMAND bash ${HERE}/check_exports.sh $<TARGET_FILE:tnm> ${WORK})
set_tests_properties(cli.export_checks PROPERTIES FIXTURES_REQUIRED cli_inputs LABELS integration)
tnm_cli_case(good_export_landxml 0 "exported level 3" export out/good --level 3 --format landxml -o good.xml)
tnm_cli_case(good_export_geotiff_needs_resolution 2 "--resolution" export out/good --level 3 --format geotiff -o good.tif)
set_tests_properties(cli.good_export_landxml cli.good_export_geotiff_needs_resolution PROPERTIES
                     FIXTURES_REQUIRED "cli_inputs;good_store")

# Networks along a tile border: a river lying on a border line and roads bridging it
# there; the border's posts give way to the river and its bridge points take the
# river's height (tnm qa passes, with snap 2 and 0).
add_test(NAME cli.border_networks
         COMMAND bash ${HERE}/check_border_networks.sh $<TARGET_FILE:tnm> ${CMAKE_CURRENT_BINARY_DIR}/border_networks)
set_tests_properties(cli.border_networks PROPERTIES LABELS integration)

# The tnm launcher starts tnm-core with the allocator's tunables (one start of the core,
# not two), passes the exit code through, and says so when the core is missing.
tnm_cli_case(launcher_sets_tunables 0 "allocator tunables: .*glibc.malloc.mmap_threshold=1048576.*glibc.malloc.top_pad=67108864"
             --log-level debug validate good.yaml)
add_test(NAME cli.launcher_without_tunables
         COMMAND ${CMAKE_COMMAND} -E env TNM_NO_HUGEPAGES=1
                 bash ${HERE}/expect.sh 0 "allocator tunables: none" $<TARGET_FILE:tnm> --log-level debug validate good.yaml
         WORKING_DIRECTORY ${WORK})
set_tests_properties(cli.launcher_without_tunables PROPERTIES FIXTURES_REQUIRED cli_inputs LABELS integration)
add_test(NAME cli.launcher_without_core
         COMMAND bash -c "mkdir -p lonely && cp '$<TARGET_FILE:tnm>' lonely/tnm && bash '${HERE}/expect.sh' 1 'tnm: cannot start .*lonely/tnm-core: No such file' ./lonely/tnm info x"
         WORKING_DIRECTORY ${WORK})
set_tests_properties(cli.launcher_without_core PROPERTIES FIXTURES_REQUIRED cli_inputs LABELS integration)

# A tile of the tiling holding only the collinear points of one border (a sliver beyond
# the curved edge of a geographic DEM's footprint) is a tile without data.
add_test(NAME cli.sliver_tile
         COMMAND bash ${HERE}/check_sliver_tile.sh $<TARGET_FILE:tnm> ${CMAKE_CURRENT_BINARY_DIR}/sliver_tile
                 ${TNM_SHARED_DATA})
set_tests_properties(cli.sliver_tile PROPERTIES LABELS integration)

# A lake over nearly the whole DEM with two hill islands, 250 m tiles: one island in a
# tile wholly inside the lake (the tile holds its ring and none of the lake's outline),
# one across a border. Water posts at the level, island posts at the terrain's heights
# (the first island was flooded before the tiles used the whole lakes), tnm qa passes.
add_test(NAME cli.lake_islands
         COMMAND python3 ${HERE}/check_lake_islands.py $<TARGET_FILE:tnm> ${CMAKE_CURRENT_BINARY_DIR}/lake_islands)
set_tests_properties(cli.lake_islands PROPERTIES LABELS integration)
add_test(NAME cli.nodata_hole
         COMMAND python3 ${HERE}/check_nodata_hole.py $<TARGET_FILE:tnm> ${CMAKE_CURRENT_BINARY_DIR}/nodata_hole)
set_tests_properties(cli.nodata_hole PROPERTIES LABELS integration)
# A DEM stored in decimetres (Int16, GDAL scale 0.1 and offset 100) and one in feet (band
# unit ft) give the metre DEM's heights; before, both were read as stored, silently.
add_test(NAME cli.height_units
         COMMAND python3 ${HERE}/check_height_units.py $<TARGET_FILE:tnm> ${CMAKE_CURRENT_BINARY_DIR}/height_units)
set_tests_properties(cli.height_units PROPERTIES LABELS integration)
add_test(NAME cli.terrain_mosaic
         COMMAND python3 ${HERE}/check_terrain_mosaic.py $<TARGET_FILE:tnm> ${CMAKE_CURRENT_BINARY_DIR}/terrain_mosaic)
set_tests_properties(cli.terrain_mosaic PROPERTIES LABELS integration)

# Random rivers, roads, lakes (half with an island) and a railway over the synthetic DEM
# in tiled jobs, seeds fixed. 7 and 27 found a causeway along a border that qa failed
# and a river held between rising lakes that rose over its own bumps; 94 a low
# tributary that pulled a confluence under a lake downstream; 5, 6 and 7 islands that a
# tile flooded where it held the island's ring but not the lake's whole outline; 350 a
# road and a railway whose river crossings were moved 32 m to a grid corner (a post off
# the river line by a rounding made a sliver there), a crack along that border.
# Checked: 1 and 2 threads byte-identical, tnm qa passes, and the exports are
# watertight, lakes flat but their islands, rivers downhill but into fixed heights.
# More seeds by hand: python3 check_random_networks.py TNM DIR 1,2,...,200
add_test(NAME cli.random_networks
         COMMAND python3 ${HERE}/check_random_networks.py $<TARGET_FILE:tnm> ${CMAKE_CURRENT_BINARY_DIR}/random_networks
                 1,2,5,6,7,10,22,27,33,41,94,350)
set_tests_properties(cli.random_networks PROPERTIES LABELS integration)
# The same checks with the DEM warped to geographic degrees first (its posts arrive
# reprojected, the borders cut between them), and with the posts as scattered points
# (a CSV, each moved up to 3 m): tiles, borders and corners triangulate samples.
add_test(NAME cli.random_networks_warped
         COMMAND ${CMAKE_COMMAND} -E env TNM_RANDOM_WARP=EPSG:4326
                 python3 ${HERE}/check_random_networks.py $<TARGET_FILE:tnm> ${CMAKE_CURRENT_BINARY_DIR}/random_warped 1,2)
set_tests_properties(cli.random_networks_warped PROPERTIES LABELS integration)
add_test(NAME cli.random_networks_points
         COMMAND ${CMAKE_COMMAND} -E env TNM_RANDOM_POINTS=1
                 python3 ${HERE}/check_random_networks.py $<TARGET_FILE:tnm> ${CMAKE_CURRENT_BINARY_DIR}/random_points 1,2)
set_tests_properties(cli.random_networks_points PROPERTIES LABELS integration)
