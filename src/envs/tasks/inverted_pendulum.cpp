// A small task of ours for learning tests (not a D4RL task: no datasets, so
// `boms run` refuses it). Score references: a random policy (~5) and the maximum (1000).
#include <cmath>

#include "envs/tasks/tasks.hpp"

namespace boms::envs::tasks {

namespace {

bool healthy(const double* qpos, const double*, int, int) {
  return std::isfinite(qpos[0]) && std::isfinite(qpos[1]) && std::abs(qpos[1]) <= 0.2;
}

bool terminal_obs(const double* obs, int) { return !(std::abs(obs[1]) <= 0.2); }

}  // namespace

const TaskSpec& inverted_pendulum() {
  static const TaskSpec t = [] {
    TaskSpec s{"inverted_pendulum",
               "inverted_pendulum.xml",
               2,
               4,
               1,
               0.0,
               0.0,
               1.0,
               0.0,
               1000,
               0,
               0.01,
               5.0,
               1000.0};
    s.healthy = healthy;
    s.terminal_obs = terminal_obs;
    return s;
  }();
  return t;
}

}  // namespace boms::envs::tasks
