cmake_minimum_required(VERSION 3.25)
project(tnm VERSION 0.1.0 LANGUAGES CXX)

# tnm: multi-resolution terrain + curve network models (TN-model).
# Layout and module dependencies: see README.md and ../shared/STYLE.md.
# app -> pipeline -> {construct, decimate, store, export, partition} -> model -> core

option(TNM_BUILD_TESTS "Build the GoogleTest suites and CLI integration tests" ON)
option(TNM_BUILD_BENCH "Build the bench target" ON)
option(TNM_WERROR "Treat warnings in tnm's own code as errors" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

include(cmake/TnmDependencies.cmake)
include(cmake/TnmCompileOptions.cmake)

# Modules in dependency order (each may only use the ones above it).
foreach(module src/core src/model partition src/config src/geo src/io src/construct
               src/decimate src/store src/export src/qa src/pipeline src/app)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt")
    add_subdirectory(${module})
  endif()
endforeach()

if(TNM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TNM_BUILD_BENCH AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt")
  add_subdirectory(bench)
endif()
