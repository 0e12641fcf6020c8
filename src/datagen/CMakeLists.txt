boms_layer(datagen
  SOURCES behavior.cpp collect.cpp datasets.cpp
  DEPS nlohmann_json::nlohmann_json boms_rl boms_nn boms_envs boms_data boms_core)
boms_torch_pch(boms_datagen)
