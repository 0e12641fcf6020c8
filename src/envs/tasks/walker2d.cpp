// Walker2d-v4 (Gymnasium v4, Farama-Foundation/Gymnasium gymnasium/envs/mujoco/walker2d_v4.py) and its D4RL
// datasets.
#include <cmath>

#include "envs/tasks/tasks.hpp"

namespace boms::envs::tasks {

namespace {

bool healthy(const double* qpos, const double*, int, int) {
  const double z = qpos[1], angle = qpos[2];
  return z > 0.8 && z < 2.0 && angle > -1.0 && angle < 1.0;
}

bool terminal_obs(const double* obs, int) {
  return !(obs[0] > 0.8 && obs[0] < 2.0 && obs[1] > -1.0 && obs[1] < 1.0);
}

}  // namespace

const TaskSpec& walker2d() {
  static const TaskSpec t = [] {
    TaskSpec s{"walker2d", "walker2d.xml", 4, 17, 6, 1.0, 1e-3, 1.0, 10.0, 1000, 1, 5e-3, 1.629008, 4592.3};
    s.healthy = healthy;
    s.terminal_obs = terminal_obs;
    s.offline = {{"medium", 5, 0.5, 5, 0.0},
                 {"medium-replay", 1, 2.5, 5, 0.0},
                 {"medium-expert", 1, 2.5, 2, 3e-4},
                 {"random", 1, 1.0, 5, 0.0, kMopoRepo},
                 {"expert", 1, 2.5, 2, 3e-4, kAsMediumExpert}};
    return s;
  }();
  return t;
}

}  // namespace boms::envs::tasks
