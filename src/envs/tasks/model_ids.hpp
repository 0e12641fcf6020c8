// Looking up a task model's objects by name (the manipulation tasks' hooks
// read their bodies, sites and joints this way, so a hook works on any Env of
// its model); a missing name is an InputError naming the task's model.
#pragma once

#include <mujoco/mujoco.h>

#include <string>

#include "core/error.hpp"

namespace boms::envs::tasks {

inline int object_id(const mjModel* m, mjtObj type, const char* name, const char* task) {
  const int id = mj_name2id(m, type, name);
  if (id < 0) throw InputError(std::string(task) + " model", std::string("an object named ") + name, "none");
  return id;
}

}  // namespace boms::envs::tasks
