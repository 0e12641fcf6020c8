# Crash-safe selection sessions (`boms select`): journal, distance files. No torch.
boms_layer(session
  SOURCES journal.cpp distance_file.cpp session.cpp
  DEPS boms_select boms_core nlohmann_json::nlohmann_json spdlog::spdlog)
