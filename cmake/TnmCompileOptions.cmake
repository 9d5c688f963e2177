# Exact-predicate code must never be built with -ffast-math, and FMA contraction
# breaks Shewchuk-style filtered predicates (DESIGN.md section 3): both are pinned here
# for every tnm target.
add_library(tnm_compile_options INTERFACE)
target_compile_options(tnm_compile_options INTERFACE
  -Wall -Wextra -Wpedantic -Wno-unused-parameter -ffp-contract=off -fno-fast-math
  $<$<BOOL:${TNM_WERROR}>:-Werror>)

# tnm_module(NAME SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# One static library per module directory, headers included as "module/file.hpp".
function(tnm_module name)
  cmake_parse_arguments(M "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(tnm_${name} STATIC ${M_SOURCES})
  target_include_directories(tnm_${name} PUBLIC ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR})
  target_link_libraries(tnm_${name} PUBLIC ${M_PUBLIC_DEPS} PRIVATE tnm_compile_options ${M_PRIVATE_DEPS})
endfunction()
