#include "rl/fqe.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "nn/device_tensor.hpp"
#include "rl/replay_buffer.hpp"

namespace boms::rl {

std::vector<std::int64_t> initial_state_rows(const data::Dataset& d) {
  std::vector<std::int64_t> rows;
  if (d.size() == 0) return rows;
  rows.push_back(0);
  for (std::int64_t i = 0; i + 1 < d.size(); ++i)
    if (d.terminals[i] || d.timeouts[i]) rows.push_back(i + 1);
  return rows;
}

FqeResult fqe_estimate(const data::Dataset& d, nn::TanhGaussianActor actor, const FqeConfig& cfg,
                       std::uint64_t seed) {
  ActorPolicy p(std::move(actor));
  return fqe_estimate(d, p, cfg, seed);
}

FqeResult fqe_estimate(const data::Dataset& d, const PolicyPtr& policy, const FqeConfig& cfg,
                       std::uint64_t seed, int expensive_rows) {
  require(policy != nullptr, "FQE", "a policy", "none");
  return fqe_estimate(d, *policy, cfg, seed, expensive_rows);
}

FqeResult fqe_estimate(const data::Dataset& d, Policy& policy, const FqeConfig& cfg, std::uint64_t seed,
                       int expensive_rows) {
  require(d.size() > 1, "FQE dataset", "at least two transitions", std::to_string(d.size()));
  auto gen = nn::make_generator(seed);
  const auto n = d.size();
  Batch all = dataset_batch(d);
  auto obs = all.obs, next = all.next_obs, act = all.act, rew = all.rew, done = all.done;
  // Transitions at timeouts have a next state from a reset: not used as targets.
  std::vector<std::int64_t> keep;
  for (std::int64_t i = 0; i < n; ++i)
    if (!d.timeouts[i]) keep.push_back(i);
  if (policy.expensive() && static_cast<std::int64_t>(keep.size()) > expensive_rows) {
    // A sample of the rows, from a generator of its own (the fit's draws stay those of `seed`).
    auto sub = nn::make_generator(core::stream_seed(seed, core::streams::fqe_rows));
    auto perm = torch::randperm(static_cast<std::int64_t>(keep.size()), sub, torch::kLong);
    std::vector<std::int64_t> picked;
    for (int k = 0; k < expensive_rows; ++k) picked.push_back(keep[perm[k].item<std::int64_t>()]);
    std::sort(picked.begin(), picked.end());
    keep = std::move(picked);
  }
  auto keep_t = nn::to_device(torch::tensor(keep, torch::kLong));
  auto o_mean = obs.mean(0), o_std = obs.std(0, false).clamp_min(1e-6);
  double r_std = rew.std().item<double>();
  double r_scale = r_std > 1e-6 ? r_std : 1.0;  // constant rewards (e.g. alive bonus only): no scaling
  auto norm = [&](const torch::Tensor& x) { return (x - o_mean) / o_std; };
  torch::Tensor an, pi_init, init_obs;
  {
    torch::NoGradGuard ng;
    const std::uint64_t aseed = core::stream_seed(seed, core::streams::fqe_actions);
    // Every row's next state for a network (as before 0.3); the kept rows' only for an expensive policy.
    // The previous action at s' is the transition's own action a (a planner's prior reads it).
    const auto prev = act.clamp(-1, 1);
    an = policy.expensive()
             ? policy.act_states(next.index_select(0, keep_t), prev.index_select(0, keep_t), true, aseed)
             : policy.act_states(next, prev, true, aseed).index_select(0, keep_t);
    auto init_rows = initial_state_rows(d);
    init_obs = obs.index_select(0, nn::to_device(torch::tensor(init_rows, torch::kLong)));
    pi_init = policy.act_states(init_obs, true, aseed);
  }
  auto x = norm(obs).index_select(0, keep_t), a = act.index_select(0, keep_t);
  auto xn = norm(next).index_select(0, keep_t);
  auto r = (rew / r_scale).index_select(0, keep_t), dn = done.index_select(0, keep_t);
  // Q of a terminating episode lies between min(0, r_min) / (1 - gamma) and max(0, r_max) / (1 - gamma).
  const double rmin = std::min(0.0, r.min().item<double>()) / (1 - cfg.gamma);
  const double rmax = std::max(0.0, r.max().item<double>()) / (1 - cfg.gamma);
  nn::Mlp q(d.obs_dim + d.act_dim, cfg.hidden, 1), q_target(d.obs_dim + d.act_dim, cfg.hidden, 1);
  q->reset(gen);
  nn::to_device(*q);
  nn::to_device(*q_target);
  nn::hard_update(*q_target, *q);
  torch::optim::AdamW opt(q->parameters(), torch::optim::AdamWOptions(cfg.lr).weight_decay(cfg.weight_decay));
  const auto m = x.size(0);
  FqeResult res;
  for (std::int64_t u = 0; u < cfg.updates; ++u) {
    auto idx = nn::randint(m, {cfg.batch_size}, gen, x.device());
    torch::Tensor target;
    {
      torch::NoGradGuard ng;
      auto qn = q_target->forward(torch::cat({xn.index_select(0, idx), an.index_select(0, idx)}, 1));
      target = (r.index_select(0, idx) + cfg.gamma * (1 - dn.index_select(0, idx)) * qn).clamp(rmin, rmax);
    }
    auto pred = q->forward(torch::cat({x.index_select(0, idx), a.index_select(0, idx)}, 1));
    auto loss = (pred - target).pow(2).mean();
    opt.zero_grad();
    loss.backward();
    opt.step();
    nn::soft_update(*q_target, *q, cfg.tau);
    if (u + 1 == cfg.updates) res.final_loss = loss.item<double>();
  }
  torch::NoGradGuard ng;
  auto v = q->forward(torch::cat({norm(init_obs), pi_init}, 1));
  res.estimate = v.mean().item<double>() * r_scale;
  res.initial_states = static_cast<int>(init_obs.size(0));
  res.rows = m;
  return res;
}

}  // namespace boms::rl
