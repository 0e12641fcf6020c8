add_executable(boms main.cpp cli_common.cpp cmd_select.cpp cmd_select_session.cpp cmd_env.cpp cmd_behavior.cpp cmd_data.cpp cmd_dynamics.cpp cmd_run.cpp cmd_inputs.cpp cmd_mopo.cpp cmd_mopo_curves.cpp
  cmd_policies.cpp cmd_rambo.cpp)
target_link_libraries(boms PRIVATE boms_session boms_loop boms_rl boms_dynamics boms_data boms_select boms_envs boms_core CLI11::CLI11 nlohmann_json::nlohmann_json)
boms_torch_pch(boms)
set_target_properties(boms PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
install(TARGETS boms RUNTIME DESTINATION bin)
