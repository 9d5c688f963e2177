include(GoogleTest)

set(TNM_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "Real test data (../shared/data)")

add_library(tnm_test_support STATIC support/synthetic.cpp)
target_include_directories(tnm_test_support PUBLIC ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(tnm_test_support PUBLIC tnm_model PRIVATE tnm_compile_options)
target_compile_definitions(tnm_test_support PUBLIC
  TNM_SHARED_DATA="${TNM_SHARED_DATA}" TNM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# tnm_unit_test(module SOURCES a_test.cpp ... DEPS tnm_x ...): one GoogleTest binary
# per module, tests discovered into ctest with the label "unit".
function(tnm_unit_test module)
  cmake_parse_arguments(T "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(tnm_${module}_tests ${T_SOURCES})
  target_link_libraries(tnm_${module}_tests PRIVATE ${T_DEPS} tnm_test_support GTest::gtest_main GTest::gmock
                        tnm_compile_options)
  gtest_discover_tests(tnm_${module}_tests DISCOVERY_TIMEOUT 120 PROPERTIES LABELS unit)
endfunction()

foreach(module core model config geo io construct decimate store export qa pipeline partition)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/unit/${module}/CMakeLists.txt")
    add_subdirectory(unit/${module})
  endif()
endforeach()
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/integration/CMakeLists.txt")
  add_subdirectory(integration)
endif()
