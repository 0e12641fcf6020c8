boms_layer(dynamics
  SOURCES probabilistic_ensemble.cpp candidates.cpp candidate_training.cpp
  DEPS boms_nn boms_envs boms_data boms_core nlohmann_json::nlohmann_json)
boms_torch_pch(boms_dynamics)
