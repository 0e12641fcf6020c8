// Recording datasets in the true environment with a policy (D4RL's protocol:
// the stochastic policy, infos/qpos and infos/qvel of the state each action
// was taken in, timeouts at the 1000-step truncation).
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "data/dataset.hpp"
#include "envs/task.hpp"
#include "envs/vec_env.hpp"

namespace boms::datagen {

// Collects exactly `transitions` transitions with `n_envs` envs in lockstep.
// on_progress(done) is called after every batched step.
data::Dataset collect_dataset(const envs::TaskSpec& task, const envs::BatchPolicy& policy,
                              std::int64_t transitions, std::uint64_t seed, int n_envs = 10,
                              const std::function<void(std::int64_t)>& on_progress = {});

}  // namespace boms::datagen
