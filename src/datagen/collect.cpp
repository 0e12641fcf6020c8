#include "datagen/collect.hpp"

#include "core/error.hpp"

namespace boms::datagen {

using envs::Env;

data::Dataset collect_dataset(const envs::TaskSpec& task, const envs::BatchPolicy& policy, std::int64_t n,
                              std::uint64_t seed, int n_envs,
                              const std::function<void(std::int64_t)>& on_progress) {
  require(n > 0, "collect_dataset", "a positive number of transitions", std::to_string(n));
  const auto& spec = task;
  envs::VecEnv vec(envs::Model::load(spec), n_envs);
  vec.reset(core::Rng(seed).derive(core::streams::collect).seed());
  data::Dataset d;
  d.obs_dim = spec.obs_dim;
  d.act_dim = spec.act_dim;
  d.nq = vec.env(0).nq();
  d.nv = vec.env(0).nv();
  d.nmocap = vec.env(0).nmocap();
  const std::size_t cap = static_cast<std::size_t>(n);
  d.observations.reserve(cap * d.obs_dim);
  d.next_observations.reserve(cap * d.obs_dim);
  d.actions.reserve(cap * d.act_dim);
  d.qpos.reserve(cap * d.nq);
  d.qvel.reserve(cap * d.nv);
  core::Rng reset_rng = core::Rng(seed).derive(core::streams::resets);
  envs::RowMatrix obs = vec.observe(), act(n_envs, spec.act_dim);
  // Each env fills its own episode; finished episodes are appended whole, so
  // the dataset's rows are contiguous episodes as in D4RL.
  std::vector<data::Dataset> ep(n_envs);
  for (auto& e : ep) {
    e.obs_dim = d.obs_dim;
    e.act_dim = d.act_dim;
    e.nq = d.nq;
    e.nv = d.nv;
    e.nmocap = d.nmocap;
  }
  envs::VecStep s;
  while (d.size() < n) {
    policy(obs, act);
    for (int i = 0; i < n_envs; ++i) {
      data::Dataset& e = ep[i];
      Env& env = vec.env(i);
      for (double q : env.qpos()) e.qpos.push_back(static_cast<float>(q));
      for (double v : env.qvel()) e.qvel.push_back(static_cast<float>(v));
      for (double p : env.mocap()) e.mocap.push_back(static_cast<float>(p));
    }
    vec.step(act, s);
    for (int i = 0; i < n_envs; ++i) {
      data::Dataset& e = ep[i];
      for (int k = 0; k < d.obs_dim; ++k) {
        e.observations.push_back(static_cast<float>(obs(i, k)));
        e.next_observations.push_back(static_cast<float>(s.obs(i, k)));
      }
      for (int k = 0; k < d.act_dim; ++k) e.actions.push_back(static_cast<float>(act(i, k)));
      e.rewards.push_back(static_cast<float>(s.reward[i]));
      e.terminals.push_back(s.terminated[i]);
      e.timeouts.push_back(s.truncated[i] && !s.terminated[i]);
      if (!vec.active(i)) {
        d.append(e);
        e = data::Dataset();
        e.obs_dim = d.obs_dim;
        e.act_dim = d.act_dim;
        e.nq = d.nq;
        e.nv = d.nv;
        e.nmocap = d.nmocap;
        core::Rng r = reset_rng.derive(core::streams::episode, reset_rng.next_u64());
        vec.env(i).reset(r);
      }
    }
    obs = vec.observe();
    if (on_progress) on_progress(std::min<std::int64_t>(d.size(), n));
  }
  d = d.head(n);
  d.metadata["task"] = spec.name;
  d.metadata["seed"] = std::to_string(seed);
  return d;
}

}  // namespace boms::datagen
