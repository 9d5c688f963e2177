# QA of a store (DESIGN.md s. 5, `tnm qa` and `tnm render`): consistency checks over
# every tile (report.json, report.html) and rendered views (hillshade + networks, PNG).
# GDAL only for rasters (hillshade, PNG), yaml-cpp only to read the store's config.yaml;
# both PRIVATE.
tnm_module(qa
  SOURCES qa_report.cpp triangle_locator.cpp level_errors.cpp link_topology.cpp hydrology_checks.cpp lake_regions.cpp
          border_match.cpp river_courses.cpp inspect_store.cpp rgb_image.cpp level_canvas.cpp render_store.cpp
          histogram_png.cpp report_html.cpp run_qa.cpp
  PUBLIC_DEPS tnm_model tnm_store
  PRIVATE_DEPS tnm_partition GDAL::GDAL yaml-cpp)
