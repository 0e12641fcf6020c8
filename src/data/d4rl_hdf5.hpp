// D4RL-format HDF5 files: observations, actions, next_observations (float32
// [N, dim]), rewards (float32 [N], or [N, 1] on reading), terminals and
// timeouts (bool [N]; integer or float accepted on reading), optional
// infos/qpos and infos/qvel, and metadata/* string attributes.
#pragma once

#include <string>

#include "data/dataset.hpp"

namespace boms::data {

// Writes atomically (a temporary file renamed into place), gzip-compressed chunks.
void write_d4rl(const std::string& path, const Dataset& d);
// Reads and validates lengths and finiteness; errors name the file and key.
// Flags (terminals, timeouts) must be 0 or 1. A file without
// next_observations (D4RL v0/v1) gets them from derive_next_observations.
Dataset read_d4rl(const std::string& path);
// Each row's next observation is the next row's within its episode (D4RL's
// qlearning_dataset); rows that end an episode (terminal, timeout, the last
// row) are dropped, since their next observation is not in the data. Warns
// with the count.
void derive_next_observations(Dataset& d, const std::string& where);
// Throws InputError unless the dataset's dims are obs_dim/act_dim.
void check_dims(const Dataset& d, int obs_dim, int act_dim, const std::string& where,
                const std::string& task);

}  // namespace boms::data
