add_executable(tnm main.cpp commands.cpp progress.cpp cmd_qa.cpp cmd_render.cpp export_area.cpp)
target_include_directories(tnm PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(tnm PRIVATE tnm_pipeline tnm_qa CLI11::CLI11 tnm_compile_options)
