boms_layer(loop
  SOURCES bank_build.cpp profile.cpp learning_curves.cpp policy_cache.cpp evaluator.cpp distance_rows.cpp run_setup.cpp
          run_session.cpp baselines.cpp oracle.cpp report.cpp boms_run.cpp rambo_candidates.cpp policy_eval.cpp
  DEPS boms_bank boms_distance boms_rl boms_session boms_select boms_dynamics boms_envs boms_data boms_core nlohmann_json::nlohmann_json)
target_compile_definitions(boms_loop PRIVATE BOMS_SOURCE_CONFIGS="${PROJECT_SOURCE_DIR}/configs")
boms_torch_pch(boms_loop)
# No copy in the build tree: a build's binaries read configs/ of the source
# tree (BOMS_SOURCE_CONFIGS), so an edited profile takes effect without a rebuild.
file(REMOVE_RECURSE ${PROJECT_BINARY_DIR}/configs)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/configs/ DESTINATION share/boms/configs)

# The code version a bank records (configure time).
execute_process(COMMAND git describe --always --dirty WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE BOMS_GIT_DESCRIBE OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(BOMS_GIT_DESCRIBE)
  set_source_files_properties(bank_build.cpp PROPERTIES COMPILE_DEFINITIONS BOMS_CODE_VERSION="${BOMS_GIT_DESCRIBE}")
endif()
