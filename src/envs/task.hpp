// The task registry: everything boms knows about a task, one file per task
// in src/envs/tasks/ (its TaskSpec: dimensions, reward, health and
// termination rules, reset rule, D4RL score references, and per dataset kind
// the MOPO and RAMBO defaults), listed once in task.cpp. A new task is that
// file, one line of the list, its MJCF in assets/ and its behavior policies
// in assets/behavior/ (docs/ARCHITECTURE.md, "Adding things").
#pragma once

#include <string>
#include <vector>

struct mjModel_;
struct mjData_;

namespace boms::core {
class Rng;
}

namespace boms::envs {

// Offline-RL defaults for one D4RL dataset kind of a task.
struct OfflineDefaults {
  std::string kind;  // "medium", "medium-replay", "medium-expert", ...
  int mopo_h = 5;    // MOPO rollout length and penalty (OfflineRL-Kit, D4RL v2)
  double mopo_lambda = 1.0;
  int rambo_h = 5;  // RAMBO rollout length and adversarial weight
  double rambo_adv_weight = 0.0;
  // Where (h, lambda) come from, shown in the run log and the report.
  const char* source =
      "OfflineRL-Kit (yihaosun1124/OfflineRL-Kit, README: suggested MOPO hyper-parameters for D4RL v2)";
};

enum class ResetRule {
  uniform,      // qpos0 + U(-r, r), qvel U(-r, r) (r = reset_noise)
  halfcheetah,  // qpos0 + U(-0.1, 0.1), qvel 0.1 N(0, 1)
};

// What one step of a task with hooks gives, computed after its substeps.
struct StepOutcome {
  double reward = 0;
  bool terminated = false;  // no bootstrapping (pen: the pen dropped)
  bool success = false;     // the task's per-step success test (pen: goal_achieved; door: open)
};

// A task whose step is not the locomotion rule (manipulation: pen, door)
// supplies these; Env calls them instead of its qpos/qvel observation,
// forward-velocity reward and health test. Each reads the model by name, so
// a hook works on any Env of its model.
struct TaskHooks {
  int nq = 0;  // the model's sizes, checked when the MJCF is loaded
  int nu = 0;
  // Once, on the compiled model (door: zero the mocap weld's offset).
  void (*prepare)(mjModel_* m) = nullptr;
  // After mj_resetData: the episode's initial state and per-episode task
  // parameters (pen: the target orientation), drawn from rng. Env calls
  // mj_forward afterwards.
  void (*reset)(const mjModel_* m, mjData_* d, core::Rng& rng) = nullptr;
  // The action (act_dim values, finite) into ctrl / mocap, before the substeps.
  void (*act)(const mjModel_* m, mjData_* d, const double* action) = nullptr;
  void (*observe)(const mjModel_* m, const mjData_* d, double* obs) = nullptr;
  // Reward, termination and success of the step just taken (obs: its observation).
  StepOutcome (*outcome)(const mjModel_* m, const mjData_* d, const double* action,
                         const double* obs) = nullptr;
  // A scripted controller from the observation alone (door: our expert), or nullptr.
  void (*scripted)(const double* obs, double* action) = nullptr;
  // Behavior policies made from it for the dataset protocol: per dataset
  // kind ("medium", "expert"), the scripted action plus N(0, noise^2) on each
  // value, clipped to [-1, 1] (D4RL samples its behavior SAC's Gaussian), and
  // with probability epsilon a uniform random action instead.
  struct ScriptedBehavior {
    const char* kind;
    double noise;
    double epsilon;
  };
  std::vector<ScriptedBehavior> scripted_behaviors;
  // An episode succeeds when `success` held on at least this many of its
  // steps (pen: more than 20, D4RL's evaluate_success; door: any step).
  int success_steps = 1;
  // mj_forward after the substeps, so positions in the observation are those
  // of the final state (Meta-World v3); false reads them one substep behind,
  // as mujoco-py did (D4RL's Adroit).
  bool forward_after_step = false;
};

struct TaskSpec {
  std::string name;       // "hopper"
  std::string asset;      // "hopper.xml"
  int frame_skip;         // mj_step calls per env step
  int obs_dim;            // qpos[1:] + qvel
  int act_dim;            // actuators, each in [-1, 1]
  double forward_weight;  // reward = w_f * x_vel + healthy - w_c * |a|^2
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
  std::vector<OfflineDefaults> offline = {};  // empty: a task without datasets (tests only)
  const TaskHooks* hooks = nullptr;           // manipulation tasks; nullptr: the locomotion rule
  // Episodes per online evaluation in `boms run` when --episodes is not given
  // (pen: 20, as the paper); 0: the profile's.
  int eval_episodes = 0;
  // What normalized_score is called in reports (door has no D4RL references).
  const char* score_name = "D4RL normalized";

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
// Tasks with hooks decide termination in TaskHooks::outcome (always healthy here).
bool is_healthy(const TaskSpec& task, const double* qpos, const double* qvel, int nq, int nv);

// Termination from an observation alone, for rollouts in learned models.
bool is_terminal_obs(const TaskSpec& task, const double* obs, int obs_dim);

// D4RL normalized score: 100 * (R - random) / (expert - random).
double normalized_score(const TaskSpec& task, double episode_return);

}  // namespace boms::envs
