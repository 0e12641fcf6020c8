#include "envs/vec_env.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/error.hpp"

namespace boms::envs {

VecEnv::VecEnv(std::shared_ptr<const Model> model, int n) {
  require(n > 0, "VecEnv", "at least one environment", std::to_string(n));
  for (int i = 0; i < n; ++i) envs_.push_back(std::make_unique<Env>(model));
}

VecEnv::VecEnv(const std::string& task, int n) : VecEnv(Model::load(task_spec(task)), n) {}

RowMatrix VecEnv::reset(std::uint64_t seed) {
  core::Rng root(seed);
  for (int i = 0; i < size(); ++i) {
    core::Rng r = root.derive(core::streams::episode, i);
    envs_[i]->reset(r);
  }
  return observe();
}

RowMatrix VecEnv::observe() const {
  RowMatrix o(size(), spec().obs_dim);
  for (int i = 0; i < size(); ++i) envs_[i]->observe_into(o.row(i).data());
  return o;
}

bool VecEnv::any_active() const {
  for (const auto& e : envs_)
    if (!e->done()) return true;
  return false;
}

void VecEnv::step(const RowMatrix& a, VecStep& out) {
  const int n = size(), od = spec().obs_dim, ad = spec().act_dim;
  if (a.rows() != n || a.cols() != ad)
    throw InputError("VecEnv step: actions", std::to_string(n) + "x" + std::to_string(ad),
                     std::to_string(a.rows()) + "x" + std::to_string(a.cols()));
  out.obs.resize(n, od);
  out.reward.setZero(n);
  out.x_velocity.setZero(n);
  out.terminated.assign(n, 0);
  out.truncated.assign(n, 0);
  out.stepped.assign(n, 0);
  out.success.assign(n, 0);
  StepResult r;
  for (int i = 0; i < n; ++i) {
    if (envs_[i]->done()) {
      envs_[i]->observe_into(out.obs.row(i).data());
      continue;
    }
    envs_[i]->step_into(std::span<const double>(a.row(i).data(), ad), r);
    for (int k = 0; k < od; ++k) out.obs(i, k) = r.obs[k];
    out.reward[i] = r.reward;
    out.x_velocity[i] = r.info.x_velocity;
    out.terminated[i] = r.terminated;
    out.truncated[i] = r.truncated;
    out.stepped[i] = 1;
    out.success[i] = r.info.success;
  }
}

double EpisodeStats::success_rate() const {
  return successes.empty() ? 0.0
                           : std::accumulate(successes.begin(), successes.end(), 0.0) / successes.size();
}

double EpisodeStats::mean_return() const {
  return returns.empty() ? 0.0 : std::accumulate(returns.begin(), returns.end(), 0.0) / returns.size();
}

EpisodeStats run_episodes(std::shared_ptr<const Model> model, const BatchPolicy& policy, int episodes,
                          std::uint64_t seed) {
  require(episodes > 0, "run_episodes", "at least one episode", std::to_string(episodes));
  VecEnv vec(std::move(model), episodes);
  RowMatrix obs = vec.reset(seed);
  RowMatrix act(episodes, vec.spec().act_dim);
  EpisodeStats st;
  st.returns.assign(episodes, 0.0);
  st.lengths.assign(episodes, 0);
  st.terminated.assign(episodes, 0);
  st.successes.assign(episodes, 0);
  std::vector<int> success_steps(episodes, 0);
  const int need = vec.spec().hooks ? vec.spec().hooks->success_steps : 0;
  VecStep s;
  while (vec.any_active()) {
    policy(obs, act);
    vec.step(act, s);
    for (int i = 0; i < episodes; ++i) {
      if (!s.stepped[i]) continue;
      st.returns[i] += s.reward[i];
      st.lengths[i] += 1;
      st.terminated[i] = s.terminated[i];
      success_steps[i] += s.success[i];
      if (need > 0 && success_steps[i] >= need) st.successes[i] = 1;
    }
    obs = s.obs;
  }
  return st;
}

BatchPolicy random_policy(std::uint64_t seed) {
  auto rng = std::make_shared<core::Rng>(seed);
  return [rng](const RowMatrix& obs, RowMatrix& act) {
    for (int i = 0; i < act.rows(); ++i)
      for (int j = 0; j < act.cols(); ++j) act(i, j) = rng->uniform(-1.0, 1.0);
  };
}

BatchPolicy scripted_policy(const TaskSpec& task) {
  if (!task.hooks || !task.hooks->scripted)
    throw InputError("policy scripted", "a task with a scripted controller (door)", "task " + task.name);
  auto f = task.hooks->scripted;
  return [f](const RowMatrix& obs, RowMatrix& act) {
    for (int i = 0; i < obs.rows(); ++i) f(obs.row(i).data(), act.row(i).data());
  };
}

BatchPolicy noisy_policy(BatchPolicy base, double noise, std::uint64_t seed, double epsilon) {
  require(noise >= 0 && std::isfinite(noise), "noisy_policy", "a noise scale >= 0", std::to_string(noise));
  require(epsilon >= 0 && epsilon <= 1, "noisy_policy", "a random-action probability in [0, 1]",
          std::to_string(epsilon));
  auto rng = std::make_shared<core::Rng>(seed);
  return [base = std::move(base), noise, epsilon, rng](const RowMatrix& obs, RowMatrix& act) {
    base(obs, act);
    for (int i = 0; i < act.rows(); ++i) {
      const bool random = epsilon > 0 && rng->uniform() < epsilon;
      for (int j = 0; j < act.cols(); ++j)
        act(i, j) =
            random ? rng->uniform(-1.0, 1.0) : std::clamp(act(i, j) + noise * rng->normal(), -1.0, 1.0);
    }
  };
}

BatchPolicy scripted_behavior(const TaskSpec& task, const std::string& kind, std::uint64_t seed) {
  if (!task.hooks) return {};
  for (const auto& b : task.hooks->scripted_behaviors)
    if (kind == b.kind) return noisy_policy(scripted_policy(task), b.noise, seed, b.epsilon);
  return {};
}

}  // namespace boms::envs
