#include "envs/task.hpp"

#include <cmath>

#include "core/error.hpp"
#include "envs/task_list.inc"  // generated from src/envs/tasks/*.cpp (src/envs/CMakeLists.txt)

namespace boms::envs {

namespace {

// The registry: every file in src/envs/tasks/, by name (BOMS_TASK_LIST is
// generated at configure time, one entry per file).
const std::vector<const TaskSpec*>& registry() {
  static const std::vector<const TaskSpec*> all = {BOMS_TASK_LIST};
  return all;
}

std::string known_list() { return name_list(task_names()); }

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

const TaskSpec& task_spec(const std::string& name) {
  for (const TaskSpec* t : registry())
    if (t->name == name) return *t;
  if (name == "half_cheetah") return task_spec("halfcheetah");
  throw InputError("task", "one of " + known_list() + " (inverted_pendulum: `boms env` and the tests only)",
                   "'" + name + "'");
}

std::vector<std::string> all_task_names() {
  std::vector<std::string> names;
  for (const TaskSpec* t : registry()) names.push_back(t->name);
  return names;
}

std::string name_list(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

std::vector<std::string> task_names() {
  std::vector<std::string> names;
  for (const TaskSpec* t : registry())
    if (!t->offline.empty()) names.push_back(t->name);
  return names;
}

bool is_healthy(const TaskSpec& task, const double* qpos, const double* qvel, int nq, int nv) {
  return task.healthy ? task.healthy(qpos, qvel, nq, nv) : true;
}

bool is_terminal_obs(const TaskSpec& task, const double* obs, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(obs[i])) return true;
  return task.terminal_obs(obs, n);
}

double normalized_score(const TaskSpec& t, double r) {
  return 100.0 * (r - t.d4rl_random_score) / (t.d4rl_expert_score - t.d4rl_random_score);
}

}  // namespace boms::envs
