# Torch-free: manifests and ensemble settings (read by `boms select` and the fuzz targets).
boms_layer(manifest DIR dynamics
  SOURCES ensemble_config.cpp manifest.cpp
  DEPS boms_core nlohmann_json::nlohmann_json)
if(BOMS_FUZZ)
  return()
endif()

boms_layer(dynamics
  SOURCES probabilistic_ensemble.cpp candidates.cpp candidate_training.cpp
  DEPS boms_manifest boms_nn boms_envs boms_data boms_core nlohmann_json::nlohmann_json)
boms_torch_pch(boms_dynamics)
