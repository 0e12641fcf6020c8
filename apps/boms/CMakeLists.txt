# Two binaries: boms-full (every command; LibTorch, MuJoCo) and boms, the
# entry point, which runs the selection service itself (no LibTorch, no
# MuJoCo) and hands every other command to boms-full (light_main.cpp).
set(BOMS_SELECT_CLI cli_common.cpp cmd_select.cpp cmd_select_session.cpp)
set_source_files_properties(cli_common.cpp PROPERTIES COMPILE_DEFINITIONS BOMS_VERSION="${PROJECT_VERSION}")
add_executable(boms_full main.cpp ${BOMS_SELECT_CLI} cmd_select_models.cpp cmd_env.cpp cmd_behavior.cpp cmd_data.cpp
  cmd_dynamics.cpp cmd_run.cpp cmd_inputs.cpp cmd_mopo.cpp cmd_mopo_curves.cpp cmd_policies.cpp cmd_rambo.cpp cmd_bench.cpp cmd_bank.cpp)
target_link_libraries(boms_full PRIVATE boms_bank boms_session boms_campaign boms_loop boms_datagen boms_rl boms_dynamics boms_data boms_select boms_envs
  boms_core CLI11::CLI11 nlohmann_json::nlohmann_json)
# no LibTorch precompiled header: apps/ includes no LibTorch (test Layers.AppsAreTorchFree)
set_target_properties(boms_full PROPERTIES OUTPUT_NAME boms-full RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(boms light_main.cpp ${BOMS_SELECT_CLI} light_models.cpp)
target_link_libraries(boms PRIVATE boms_session boms_manifest boms_select boms_core CLI11::CLI11
  nlohmann_json::nlohmann_json)
set_target_properties(boms PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
add_dependencies(boms boms_full)  # it hands most commands to boms-full
install(TARGETS boms boms_full RUNTIME DESTINATION bin)
