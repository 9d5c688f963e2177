tnm_unit_test(partition SOURCES tiling_scheme_test.cpp border_profile_test.cpp cut_polyline_test.cpp shard_test.cpp
              DEPS tnm_partition)
