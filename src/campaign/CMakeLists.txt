boms_layer(campaign
  SOURCES bank_build.cpp learning_curves.cpp rambo_candidates.cpp policy_eval.cpp model_check.cpp
          planner_influence.cpp
  DEPS boms_loop boms_bank boms_distance boms_datagen boms_rl boms_session boms_select boms_dynamics boms_envs boms_data
       boms_core nlohmann_json::nlohmann_json)
boms_torch_pch(boms_campaign)

# The code version a bank records (configure time).
execute_process(COMMAND git describe --always --dirty WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE BOMS_GIT_DESCRIBE OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(BOMS_GIT_DESCRIBE)
  set_source_files_properties(bank_build.cpp PROPERTIES COMPILE_DEFINITIONS BOMS_CODE_VERSION="${BOMS_GIT_DESCRIBE}")
endif()
