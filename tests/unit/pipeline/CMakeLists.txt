tnm_unit_test(pipeline SOURCES input_report_test.cpp resume_test.cpp input_hash_test.cpp feature_checks_test.cpp
              DEPS tnm_pipeline)
