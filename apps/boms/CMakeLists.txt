add_executable(boms main.cpp cli_common.cpp cmd_select.cpp cmd_env.cpp)
target_link_libraries(boms PRIVATE boms_select boms_envs boms_core CLI11::CLI11 nlohmann_json::nlohmann_json)
set_target_properties(boms PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
install(TARGETS boms RUNTIME DESTINATION bin)
