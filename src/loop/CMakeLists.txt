boms_layer(loop
  SOURCES profile.cpp policy_cache.cpp evaluator.cpp distance_rows.cpp run_setup.cpp
          run_session.cpp baselines.cpp oracle.cpp report.cpp boms_run.cpp
  DEPS boms_bank boms_distance boms_datagen boms_rl boms_session boms_select boms_dynamics boms_envs boms_data boms_core nlohmann_json::nlohmann_json)
target_compile_definitions(boms_loop PRIVATE BOMS_SOURCE_CONFIGS="${PROJECT_SOURCE_DIR}/configs")
boms_torch_pch(boms_loop)
# No copy in the build tree: a build's binaries read configs/ of the source
# tree (BOMS_SOURCE_CONFIGS), so an edited profile takes effect without a rebuild.
file(REMOVE_RECURSE ${PROJECT_BINARY_DIR}/configs)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/configs/ DESTINATION share/boms/configs)

