# tnm-core is the program; tnm is a small launcher that starts it with the allocator's
# start-up tunables set (launcher.cpp), so the core, which links GDAL, starts once.
add_executable(tnm_program main.cpp commands.cpp progress.cpp cmd_qa.cpp cmd_render.cpp export_area.cpp)
set_target_properties(tnm_program PROPERTIES OUTPUT_NAME tnm-core)
target_include_directories(tnm_program PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(tnm_program PRIVATE tnm_pipeline tnm_qa CLI11::CLI11 tnm_compile_options)

add_executable(tnm launcher.cpp ${PROJECT_SOURCE_DIR}/src/core/huge_pages.cpp)
target_include_directories(tnm PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(tnm PRIVATE tnm_compile_options)
add_dependencies(tnm tnm_program)
