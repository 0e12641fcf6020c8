// Hopper-v4 (Gymnasium v4, Farama-Foundation/Gymnasium gymnasium/envs/mujoco/hopper_v4.py) and its D4RL
// datasets.
#include <cmath>

#include "envs/tasks/tasks.hpp"

namespace boms::envs::tasks {

namespace {

bool healthy(const double* qpos, const double* qvel, int nq, int nv) {
  const double z = qpos[1], angle = qpos[2];
  for (int i = 2; i < nq; ++i)
    if (!(std::abs(qpos[i]) < 100.0)) return false;  // also false for NaN
  for (int i = 0; i < nv; ++i)
    if (!(std::abs(qvel[i]) < 100.0)) return false;
  return z > 0.7 && angle > -0.2 && angle < 0.2;
}

// obs = qpos[1:] + qvel: obs[0] is the height, obs[1] the angle.
bool terminal_obs(const double* obs, int n) {
  for (int i = 1; i < n; ++i)
    if (!(std::abs(obs[i]) < 100.0)) return true;
  return !(obs[0] > 0.7 && std::abs(obs[1]) < 0.2);
}

}  // namespace

const TaskSpec& hopper() {
  static const TaskSpec t = [] {
    TaskSpec s{"hopper", "hopper.xml", 4, 11, 3, 1.0, 1e-3, 1.0, 10.0, 1000, 1, 5e-3, -20.272305, 3234.3};
    s.healthy = healthy;
    s.terminal_obs = terminal_obs;
    s.offline = {{"medium", 5, 5.0, 5, 3e-4},
                 {"medium-replay", 5, 2.5, 5, 3e-4},
                 {"medium-expert", 5, 5.0, 5, 0.0},
                 {"random", 5, 1.0, 5, 0.0, kMopoRepo},
                 {"expert", 5, 5.0, 5, 0.0, kAsMediumExpert}};
    return s;
  }();
  return t;
}

}  // namespace boms::envs::tasks
