// A MuJoCo environment with Gymnasium v4 semantics (locomotion; manipulation
// tasks through their TaskHooks):
//   obs = env.reset(seed);
//   StepResult r = env.step(action);   // obs, reward, terminated, truncated, info
// Truncation at max_episode_steps is kept apart from termination.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/rng.hpp"
#include "envs/task.hpp"

struct mjModel_;
struct mjData_;

namespace boms::envs {

// Where the MJCF assets are: $BOMS_ASSETS, then <exe>/../assets,
// <exe>/../share/boms/assets, then the source tree the binary was built from.
std::string asset_dir();
std::string asset_path(const std::string& file);  // IoError naming every place tried

// The compiled model of a task, shared read-only by any number of envs.
class Model {
 public:
  static std::shared_ptr<const Model> load(const TaskSpec& spec);  // from asset_dir()
  static std::shared_ptr<const Model> load_file(const TaskSpec& spec, const std::string& path);
  ~Model();
  const mjModel_* raw() const { return m_; }
  const TaskSpec& spec() const { return *spec_; }
  int nq() const;
  int nv() const;
  double dt() const;                            // timestep * frame_skip, seconds
  std::vector<std::string> body_names() const;  // without the world body
  std::vector<double> body_masses() const;      // kg, same order

 private:
  Model() = default;
  mjModel_* m_ = nullptr;
  const TaskSpec* spec_ = nullptr;
};

struct StepInfo {
  double x_position = 0;      // qpos[0] after the step
  double x_velocity = 0;      // (x after - x before) / dt
  double reward_forward = 0;  // forward_weight * x_velocity
  double reward_ctrl = 0;     // -ctrl_cost_weight * |a|^2
  double reward_healthy = 0;  // healthy_reward
  bool success = false;       // tasks with hooks: the step's success test (TaskHooks)
};

struct StepResult {
  std::vector<double> obs;
  double reward = 0;
  bool terminated = false;  // unhealthy: no bootstrapping
  bool truncated = false;   // time limit reached: bootstrapping continues
  StepInfo info;
};

class Env {
 public:
  explicit Env(std::shared_ptr<const Model> model);
  explicit Env(const std::string& task);  // loads the task's model
  explicit Env(const TaskSpec& task);
  ~Env();
  Env(const Env&) = delete;
  Env& operator=(const Env&) = delete;

  const TaskSpec& spec() const { return model_->spec(); }
  int obs_dim() const { return spec().obs_dim; }
  int act_dim() const { return spec().act_dim; }
  double dt() const { return model_->dt(); }
  int nq() const { return model_->nq(); }
  int nv() const { return model_->nv(); }
  const Model& model() const { return *model_; }

  std::vector<double> reset(std::uint64_t seed);
  std::vector<double> reset(core::Rng& rng);
  // Throws InputError for an action of the wrong size or with NaN/inf, and
  // when the episode has ended and reset() was not called.
  StepResult step(std::span<const double> action);
  void step_into(std::span<const double> action, StepResult& out);  // no allocation

  std::vector<double> observe() const;
  void observe_into(double* obs) const;
  std::vector<double> qpos() const;
  std::vector<double> qvel() const;
  int nmocap() const;
  // The mocap bodies' poses, pos (3) then quat (4) each: the state outside
  // qpos of the manipulation tasks (pen's target; door's end effector, door).
  std::vector<double> mocap() const;
  void set_mocap(std::span<const double> poses);  // 7 * nmocap values; runs mj_forward
  // Sets the simulator state (and runs mj_forward); sizes checked. Mocap
  // bodies (pen's target, door's end effector and door) keep their poses.
  void set_state(std::span<const double> qpos, std::span<const double> qvel);
  int elapsed_steps() const { return steps_; }
  bool done() const { return done_; }
  mjData_* raw_data() { return d_; }

 private:
  void step_hooks(std::span<const double> action, StepResult& out);  // TaskHooks tasks

  std::shared_ptr<const Model> model_;
  mjData_* d_ = nullptr;
  int steps_ = 0;
  bool done_ = true;  // until reset()
};

}  // namespace boms::envs
