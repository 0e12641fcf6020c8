add_executable(boms main.cpp cli_common.cpp cmd_select.cpp)
target_link_libraries(boms PRIVATE boms_select boms_core CLI11::CLI11)
set_target_properties(boms PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
