// HalfCheetah-v4 (Gymnasium v4, Farama-Foundation/Gymnasium gymnasium/envs/mujoco/halfcheetah_v4.py) and its
// D4RL datasets: never unhealthy; model rollouts stop only on non-finite or exploding observations.
#include <cmath>

#include "envs/tasks/tasks.hpp"

namespace boms::envs::tasks {

namespace {

bool healthy(const double*, const double*, int, int) { return true; }

bool terminal_obs(const double* obs, int n) {
  for (int i = 0; i < n; ++i)
    if (!(std::abs(obs[i]) < 100.0)) return true;
  return false;
}

}  // namespace

const TaskSpec& halfcheetah() {
  static const TaskSpec t = [] {
    TaskSpec s{"halfcheetah", "half_cheetah.xml", 5,      17, 6, 1.0, 0.1, 0.0, 0.0, 1000, 1,
               0.1,           -280.178953,        12135.0};
    s.reset_rule = ResetRule::halfcheetah;
    s.healthy = healthy;
    s.terminal_obs = terminal_obs;
    s.offline = {{"medium", 5, 0.5, 5, 3e-4},
                 {"medium-replay", 5, 0.5, 5, 3e-4},
                 {"medium-expert", 5, 2.5, 5, 0.0},
                 {"random", 5, 0.5, 5, 0.0, kMopoRepo},
                 {"expert", 5, 2.5, 5, 0.0, kAsMediumExpert}};
    return s;
  }();
  return t;
}

}  // namespace boms::envs::tasks
