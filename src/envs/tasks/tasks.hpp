// One function per task file; task.cpp lists them (the registry).
#pragma once

#include "envs/task.hpp"

namespace boms::envs::tasks {

// Sources of the offline defaults that the spec's OfflineRL-Kit table lacks.
// random: the MOPO authors' per-dataset configs (tianheyu927/mopo,
// examples/config/d4rl/<task>_random.py: rollout_length, penalty_coeff).
inline constexpr const char* kMopoRepo = "MOPO's configs (tianheyu927/mopo, examples/config/d4rl/*_random.py)";
// expert: no published (h, lambda) for MOPO or RAMBO; our choice is the same
// task's medium-expert row (the expert half is what that dataset adds).
inline constexpr const char* kAsMediumExpert = "none published; boms uses the task's medium-expert row";

const TaskSpec& hopper();
const TaskSpec& walker2d();
const TaskSpec& halfcheetah();
const TaskSpec& inverted_pendulum();

}  // namespace boms::envs::tasks
