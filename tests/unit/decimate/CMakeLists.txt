tnm_unit_test(decimate
  SOURCES build_levels_test.cpp lattice_start_test.cpp forced_removal_test.cpp fast_predicates_test.cpp bucket_queue_test.cpp collapse_queue_test.cpp test_models.cpp
  DEPS tnm_decimate tnm_partition tnm_store tnm_construct)
