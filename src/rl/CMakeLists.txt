boms_layer(rl
  SOURCES configs.cpp replay_buffer.cpp sac.cpp stacked_sac.cpp stacked_mopo.cpp policy_learner.cpp policy.cpp actor_file.cpp
          online_sac.cpp mopo.cpp rambo.cpp bc.cpp fqe.cpp planner.cpp finetune.cpp
  DEPS nlohmann_json::nlohmann_json boms_dynamics boms_nn boms_envs boms_data boms_core)
boms_torch_pch(boms_rl)
