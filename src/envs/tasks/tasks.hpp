// One function per task file; task.cpp lists them (the registry).
#pragma once

#include "envs/task.hpp"

namespace boms::envs::tasks {

const TaskSpec& hopper();
const TaskSpec& walker2d();
const TaskSpec& halfcheetah();
const TaskSpec& inverted_pendulum();

}  // namespace boms::envs::tasks
