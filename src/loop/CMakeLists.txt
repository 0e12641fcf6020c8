boms_layer(loop
  SOURCES profile.cpp policy_cache.cpp evaluator.cpp boms_run.cpp
  DEPS boms_distance boms_rl boms_select boms_dynamics boms_envs boms_data boms_core nlohmann_json::nlohmann_json)
target_compile_definitions(boms_loop PRIVATE BOMS_SOURCE_CONFIGS="${PROJECT_SOURCE_DIR}/configs")
boms_torch_pch(boms_loop)
add_custom_target(boms_configs ALL
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${PROJECT_SOURCE_DIR}/configs ${PROJECT_BINARY_DIR}/configs)
add_dependencies(boms_loop boms_configs)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/configs/ DESTINATION share/boms/configs)
