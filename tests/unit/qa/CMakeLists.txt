# The QA checks on hand-built models, and on stores built by the tiled pipeline from a
# small synthetic job (GDAL writes its inputs; the io tests' fixtures are reused).
tnm_unit_test(qa
  SOURCES qa_checks_test.cpp planted_faults_test.cpp render_test.cpp qa_fixtures.cpp ../io/gdal_fixtures.cpp
  DEPS tnm_qa tnm_pipeline tnm_config tnm_store tnm_partition GDAL::GDAL nlohmann_json::nlohmann_json)
