// Datasets by D4RL's protocol, cached in a data directory.
#pragma once

#include <cstdint>
#include <string>

#include "data/dataset.hpp"

namespace boms::rl {
class ReplayBuffer;  // rl/replay_buffer.hpp
}

namespace boms::rl {

struct DatasetRequest {
  std::string task, kind;        // kind: random, medium, medium-replay, expert, medium-expert
  std::int64_t size = 1000000;   // transitions (medium-expert: per part)
  std::uint64_t seed = 0;
  std::string data_dir;          // "" = data::default_data_dir()
  std::string run_dir;           // medium-replay: the behavior run (default runs/behavior-TASK)
  bool force = false;            // rebuild even if cached
};

// <dir>/<task>-<kind>[-<size>][-s<seed>].hdf5 (no size suffix for the default
// 1M, no seed suffix for seed 0): the seed makes the data, so it names the file
// (a seed-3 run never reuses, or leaves behind, the seed-0 dataset).
std::string dataset_path(const std::string& dir, const std::string& name, std::int64_t size, std::uint64_t seed = 0);
// Makes the dataset (random / medium / expert: collected with the stochastic
// policy; medium-replay: the behavior run's replay buffer up to the medium
// checkpoint; medium-expert: medium + expert).
data::Dataset make_dataset(const DatasetRequest& r);
// The cached file's path, making it first when missing.
std::string ensure_dataset(const DatasetRequest& r);
// Rows of a sequential single-env replay buffer as a dataset; episode ends
// without a terminal (where next_obs[i] != obs[i+1]) become timeouts.
data::Dataset dataset_from_replay(const ReplayBuffer& buf, std::int64_t rows, const std::string& task);

}  // namespace boms::rl
