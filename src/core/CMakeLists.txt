boms_layer(core
  SOURCES claim.cpp error.cpp fields.cpp files.cpp hash.cpp process.cpp rng.cpp config.cpp log.cpp progress.cpp
  DEPS tomlplusplus::tomlplusplus spdlog::spdlog fmt::fmt nlohmann_json::nlohmann_json)
