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
Dataset read_d4rl(const std::string& path);
// Throws InputError unless the dataset's dims are obs_dim/act_dim.
void check_dims(const Dataset& d, int obs_dim, int act_dim, const std::string& where, const std::string& task);

}  // namespace boms::data
