# Benchmarks (not timed tests); run them by hand, e.g. build/bench/decimate_bench dem.
# decimate_bench: level building on a synthetic fractal DEM and on real DEMs (GDAL).
add_executable(decimate_bench decimate_bench.cpp ${PROJECT_SOURCE_DIR}/tests/support/synthetic.cpp)
target_include_directories(decimate_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(decimate_bench PRIVATE tnm_decimate GDAL::GDAL tnm_compile_options)
target_compile_definitions(decimate_bench PRIVATE TNM_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")
# tnm_bench: the whole single-tile pipeline stage by stage with a CGAL-only baseline
# (issue 8); run through bench/run.sh. CGAL is linked here only for the baseline.
add_executable(tnm_bench tnm_bench.cpp ${PROJECT_SOURCE_DIR}/tests/support/synthetic.cpp)
target_include_directories(tnm_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(tnm_bench PRIVATE tnm_pipeline CGAL::CGAL GDAL::GDAL tnm_compile_options)
# Rows are designated initializers that name only the fields they fill.
target_compile_options(tnm_bench PRIVATE -Wno-missing-field-initializers)
target_compile_definitions(tnm_bench PRIVATE TNM_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data"
                                             TNM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The bench's smoke test (issue 8): `bench/run.sh --quick` on the targets as built; it
# checks nothing about speed, only that every case and the tiled runs go through and the
# summary is printed. Its run goes to the build tree, not to bench/RESULTS.md.
add_test(NAME bench.quick
         COMMAND ${CMAKE_COMMAND} -E env TNM_BENCH_NO_BUILD=1 TNM_BENCH_BUILD=${CMAKE_BINARY_DIR}
                 TNM_BENCH_RESULTS=${CMAKE_CURRENT_BINARY_DIR}/RESULTS.quick.md
                 TNM_BENCH_WORK=${CMAKE_CURRENT_BINARY_DIR}/quick
                 bash ${PROJECT_SOURCE_DIR}/bench/run.sh --quick)
set_tests_properties(bench.quick PROPERTIES LABELS integration TIMEOUT 900
                     PASS_REGULAR_EXPRESSION "\\*\\*summary:\\*\\* .*tiled: [0-9]+ cells")
# QA on the bench's generated tiled job (sampled roads bridging rivers on a fractal
# DEM): `tnm qa` passes, every deck at or above its water.
add_test(NAME cli.qa_generated_job
         COMMAND bash ${PROJECT_SOURCE_DIR}/tests/integration/check_qa_generated.sh $<TARGET_FILE:tnm>
                 $<TARGET_FILE:tnm_bench> ${CMAKE_CURRENT_BINARY_DIR}/qa_generated)
set_tests_properties(cli.qa_generated_job PROPERTIES LABELS integration TIMEOUT 300)
# Tiles evaluated again from a kept construction (pipeline/tiled_job.cpp) give the store
# a fresh construction gives, on the bench's generated raster and scattered-points jobs.
add_test(NAME cli.kept_construction
         COMMAND bash ${PROJECT_SOURCE_DIR}/tests/integration/check_kept.sh $<TARGET_FILE:tnm>
                 $<TARGET_FILE:tnm_bench> ${CMAKE_CURRENT_BINARY_DIR}/kept)
set_tests_properties(cli.kept_construction PROPERTIES LABELS integration TIMEOUT 300)
