tnm_unit_test(store SOURCES tile_file_test.cpp border_file_test.cpp atomic_file_test.cpp manifest_test.cpp
                     background_sync_test.cpp DEPS tnm_store)
