// The task registry: everything boms knows about a task, one file per task
// in src/envs/tasks/ (its TaskSpec: dimensions, reward, health and
// termination rules, reset rule, D4RL score references, and per dataset kind
// the MOPO and RAMBO defaults), listed once in task.cpp. A new task is that
// file, one line of the list, its MJCF in assets/ and its behavior policies
// in assets/behavior/ (docs/ARCHITECTURE.md, "Adding things").
#pragma once

#include <string>
#include <vector>

namespace boms::envs {

// Offline-RL defaults for one D4RL dataset kind of a task.
struct OfflineDefaults {
  std::string kind;             // "medium", "medium-replay", "medium-expert", ...
  int mopo_h = 5;               // MOPO rollout length and penalty (OfflineRL-Kit, D4RL v2)
  double mopo_lambda = 1.0;
  int rambo_h = 5;              // RAMBO rollout length and adversarial weight
  double rambo_adv_weight = 0.0;
  // Where (h, lambda) come from, shown in the run log and the report.
  const char* source = "OfflineRL-Kit (shared/specs/offline-mbrl.md)";
};

enum class ResetRule {
  uniform,      // qpos0 + U(-r, r), qvel U(-r, r) (r = reset_noise)
  halfcheetah,  // qpos0 + U(-0.1, 0.1), qvel 0.1 N(0, 1)
};

struct TaskSpec {
  std::string name;          // "hopper"
  std::string asset;         // "hopper.xml"
  int frame_skip;            // mj_step calls per env step
  int obs_dim;               // qpos[1:] + qvel
  int act_dim;               // actuators, each in [-1, 1]
  double forward_weight;     // reward = w_f * x_vel + healthy - w_c * |a|^2
  double ctrl_cost_weight;
  double healthy_reward;     // 0 for halfcheetah
  double qvel_clip;          // 0: no clipping in the observation
  int max_episode_steps;     // truncation (not termination)
  int obs_qpos_skip;         // leading qpos entries left out of the observation (x position)
  double reset_noise;        // uniform(-r, r) on qpos and qvel (halfcheetah: its own rule)
  double d4rl_random_score;  // references of the D4RL normalized score
  double d4rl_expert_score;
  ResetRule reset_rule = ResetRule::uniform;
  // Health of the true state after a step (false: terminated).
  bool (*healthy)(const double* qpos, const double* qvel, int nq, int nv) = nullptr;
  // Termination from an observation alone (model rollouts).
  bool (*terminal_obs)(const double* obs, int obs_dim) = nullptr;
  std::vector<OfflineDefaults> offline;  // empty: a task without datasets (tests only)

  const OfflineDefaults* defaults(const std::string& kind) const;  // nullptr for an unknown kind
  std::vector<std::string> kinds() const;                          // the kinds of `offline`
};

// The spec of a task by name ("hopper", "walker2d", "halfcheetah", also
// "half_cheetah"; "inverted_pendulum", a small task for tests); an unknown
// name is an InputError listing the known ones.
const TaskSpec& task_spec(const std::string& name);
// The tasks with datasets (offline defaults), in registry order (by name).
std::vector<std::string> task_names();
// Every registered task, those without datasets too ("inverted_pendulum").
std::vector<std::string> all_task_names();
// Names joined with ", ", for help texts and messages.
std::string name_list(const std::vector<std::string>& names);

// Health of the true state (qpos, qvel), checked after each step. Unhealthy
// terminates the episode (hopper, walker2d); halfcheetah is always healthy.
bool is_healthy(const TaskSpec& task, const double* qpos, const double* qvel, int nq, int nv);

// Termination from an observation alone, for rollouts in learned models.
bool is_terminal_obs(const TaskSpec& task, const double* obs, int obs_dim);

// D4RL normalized score: 100 * (R - random) / (expert - random).
double normalized_score(const TaskSpec& task, double episode_return);

}  // namespace boms::envs
