# Benchmark banks and their replay (`boms bench --bank`): the paper's tables
# from stored returns and distance matrices. No torch, no MuJoCo.
boms_layer(bank
  SOURCES bank.cpp trials.cpp tables.cpp anova.cpp
  DEPS boms_select boms_core nlohmann_json::nlohmann_json Threads::Threads)
