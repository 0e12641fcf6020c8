// What the task files share. Each file src/envs/tasks/NAME.cpp defines
// `const TaskSpec& NAME()` in this namespace; the registry (task.cpp) lists
// them through a header generated from the folder (src/envs/CMakeLists.txt).
#pragma once

#include "envs/task.hpp"

namespace boms::envs::tasks {

// Sources of the offline defaults that the spec's OfflineRL-Kit table lacks.
// random: the MOPO authors' per-dataset configs (tianheyu927/mopo,
// examples/config/d4rl/<task>_random.py: rollout_length, penalty_coeff).
inline constexpr const char* kMopoRepo =
    "MOPO's configs (tianheyu927/mopo, examples/config/d4rl/*_random.py)";
// expert: no published (h, lambda) for MOPO or RAMBO; our choice is the same
// task's medium-expert row (the expert half is what that dataset adds).
inline constexpr const char* kAsMediumExpert = "none published; boms uses the task's medium-expert row";

// Door-open's reward and success from its observation, the door hinge angle
// (rad, opening is negative) and the grip action (door.cpp; tests use it on
// hand-set states).
StepOutcome door_outcome(const double* obs, double door_angle, double grip);

}  // namespace boms::envs::tasks
