#include "envs/task.hpp"

#include <cmath>

#include "core/error.hpp"
#include "envs/tasks/tasks.hpp"

namespace boms::envs {

namespace {

// The registry: one line per task, in TaskId order.
const std::vector<const TaskSpec*>& registry() {
  static const std::vector<const TaskSpec*> all = {
      &tasks::hopper(),
      &tasks::walker2d(),
      &tasks::halfcheetah(),
      &tasks::inverted_pendulum(),
  };
  return all;
}

std::string known_list() {
  std::string s;
  for (const auto& n : task_names()) s += (s.empty() ? "" : ", ") + n;
  return s;
}

}  // namespace

const OfflineDefaults* TaskSpec::defaults(const std::string& kind) const {
  for (const auto& d : offline)
    if (d.kind == kind) return &d;
  return nullptr;
}

std::vector<std::string> TaskSpec::kinds() const {
  std::vector<std::string> k;
  for (const auto& d : offline) k.push_back(d.kind);
  return k;
}

const TaskSpec& task_spec(TaskId id) {
  const auto i = static_cast<std::size_t>(id);
  require(i < registry().size(), "task id", "a registered task", std::to_string(i));
  return *registry()[i];
}

const TaskSpec& task_spec(const std::string& name) {
  for (const TaskSpec* t : registry())
    if (t->name == name) return *t;
  if (name == "half_cheetah") return tasks::halfcheetah();
  throw InputError("task", "one of " + known_list() + " (inverted_pendulum: `boms env` and the tests only)",
                   "'" + name + "'");
}

std::vector<std::string> task_names() {
  std::vector<std::string> names;
  for (const TaskSpec* t : registry())
    if (!t->offline.empty()) names.push_back(t->name);
  return names;
}

bool is_healthy(TaskId id, const double* qpos, const double* qvel, int nq, int nv) {
  return task_spec(id).healthy(qpos, qvel, nq, nv);
}

bool is_terminal_obs(TaskId id, const double* obs, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(obs[i])) return true;
  return task_spec(id).terminal_obs(obs, n);
}

double normalized_score(TaskId id, double r) {
  const TaskSpec& t = task_spec(id);
  return 100.0 * (r - t.d4rl_random_score) / (t.d4rl_expert_score - t.d4rl_random_score);
}

}  // namespace boms::envs
