# Every third-party dependency, found once, with the Debian 12 package to install
# when it is missing. scripts/install-deps.sh installs all of them.

macro(tnm_require pkg debian)
  find_package(${pkg} ${ARGN})
  if(NOT ${pkg}_FOUND)
    message(FATAL_ERROR "tnm: ${pkg} not found. On Debian 12: apt-get install ${debian}"
                        " (or run scripts/install-deps.sh)")
  endif()
endmacro()

tnm_require(TBB "libtbb-dev" CONFIG QUIET)
tnm_require(GDAL "libgdal-dev" CONFIG QUIET)
tnm_require(yaml-cpp "libyaml-cpp-dev" CONFIG QUIET)
tnm_require(nlohmann_json "nlohmann-json3-dev" CONFIG QUIET)
tnm_require(CLI11 "libcli11-dev" CONFIG QUIET)
tnm_require(spdlog "libspdlog-dev" CONFIG QUIET)
tnm_require(fmt "libfmt-dev" CONFIG QUIET)
# zlib: CRC-32 of store files and sections (its sliced implementation, ~10x a byte table).
tnm_require(ZLIB "zlib1g-dev" QUIET)

# CGAL 5.5 is header-only; it needs GMP/MPFR and Boost headers for exact kernels.
set(CGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE TRUE)
tnm_require(CGAL "libcgal-dev libgmp-dev libmpfr-dev libboost-dev" CONFIG QUIET)

# GeographicLib ships a find module (not a config) in Debian.
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
tnm_require(GeographicLib "libgeographiclib-dev" QUIET)
if(NOT TARGET GeographicLib::GeographicLib)
  add_library(GeographicLib::GeographicLib INTERFACE IMPORTED)
  target_include_directories(GeographicLib::GeographicLib INTERFACE ${GeographicLib_INCLUDE_DIRS})
  target_link_libraries(GeographicLib::GeographicLib INTERFACE ${GeographicLib_LIBRARIES})
endif()

# tinygltf: Debian ships it as a shared library (libtinygltf.so, built with stb and
# nlohmann-json) with a CMake config; the glb writer links it from src/export.
tnm_require(TinyGLTF "libtinygltf-dev" CONFIG QUIET)

if(TNM_BUILD_TESTS)
  tnm_require(GTest "libgtest-dev libgmock-dev" CONFIG QUIET)
endif()
