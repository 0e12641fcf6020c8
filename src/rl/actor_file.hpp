// Actor files (Sac::save_actor: weights with metadata obs_dim, act_dim,
// hidden) loaded, compared, resealed and turned into batch policies. No
// LibTorch in this header: the CLI calls these entry points directly.
#pragma once

#include <cstdint>
#include <string>

#include "envs/vec_env.hpp"
#include "nn/fwd.hpp"

namespace boms::rl {

// Loads any actor file saved by Sac::save_actor; its hidden sizes from its metadata.
nn::TanhGaussianActor load_actor_file(const std::string& path, int obs_dim, int act_dim);
// The actor saved in `path` as a batch policy for envs::run_episodes;
// stochastic actions draw from a generator seeded with `seed`.
envs::BatchPolicy actor_file_policy(const std::string& path, int obs_dim, int act_dim, bool deterministic,
                                    std::uint64_t seed);
// The largest absolute difference between the parameters of two actor files
// (0: the same policy); +inf when their shapes differ.
double actor_max_abs_diff(const std::string& a, const std::string& b, int obs_dim, int act_dim);
// Re-saves an actor file with a tensor checksum (files written before boms 0.2); its metadata kept.
void reseal_actor_file(const std::string& path);

}  // namespace boms::rl
