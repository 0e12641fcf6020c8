// Where datasets are cached: --data-dir, else $BOMS_DATA_DIR, else
// $XDG_CACHE_HOME/boms/datasets, else ~/.cache/boms/datasets.
#pragma once

#include <string>

namespace boms::data {

std::string default_data_dir();
// "hopper-medium-replay" -> task "hopper", kind "medium-replay"; InputError otherwise.
struct DatasetName {
  std::string task, kind;
};
DatasetName parse_dataset_name(const std::string& name);
// Locomotion's D4RL kinds, then Adroit's (pen: human, cloned, expert; mixed is the BOMS paper's).
const char* const kKinds[] = {"random",        "medium", "medium-replay", "expert",
                              "medium-expert", "human",  "cloned",        "mixed"};

}  // namespace boms::data
