#include "campaign/model_check.hpp"

#include <cmath>
#include <functional>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "dynamics/candidates.hpp"
#include "envs/env.hpp"
#include "nn/device_tensor.hpp"
#include "nn/layers.hpp"
#include "rl/actor_file.hpp"
#include "rl/mopo.hpp"

namespace boms::campaign {

namespace {
torch::Tensor rows_of(const std::vector<std::vector<double>>& v) {
  const auto n = static_cast<std::int64_t>(v.size()),
             k = static_cast<std::int64_t>(v.empty() ? 0 : v[0].size());
  auto t = torch::empty({n, k});
  float* p = t.data_ptr<float>();
  for (std::int64_t i = 0; i < n; ++i)
    for (std::int64_t j = 0; j < k; ++j) p[i * k + j] = static_cast<float>(v[i][j]);
  return nn::to_device(t);
}
std::vector<double> column_rmse(const torch::Tensor& err) {
  auto r = nn::host(err.pow(2).mean(0).sqrt()).contiguous();
  return std::vector<double>(r.data_ptr<float>(), r.data_ptr<float>() + r.numel());
}

// Closed loop: the episode's first state replayed inside the model (mean
// prediction, the policy's deterministic actions) until the termination
// function fires or `cap` steps.
void replay_in_model(const envs::TaskSpec& task, dynamics::ProbabilisticEnsemble& model,
                     nn::TanhGaussianActor& actor, const std::vector<double>& first, int cap, ModelCheck& c) {
  auto s = rows_of({first});
  double mret = 0;
  int len = 0;
  while (len < cap) {
    auto st = model->mean_step(s, actor->deterministic(s));
    mret += st.reward.item<double>();
    ++len;
    s = st.next_obs;
    if (rl::terminal_flags(task, s)[0][0].item<float>() > 0.5f) break;
  }
  c.model_lengths.push_back(len);
  c.model_returns.push_back(mret);
}

torch::Tensor obs_penalty(dynamics::ProbabilisticEnsemble& model, const torch::Tensor& o,
                          const torch::Tensor& a) {
  auto [mean, logvar] = model->predict_members(o, a);
  return dynamics::ProbabilisticEnsembleImpl::penalty_of("aleatoric_obs", mean, (0.5 * logvar).exp(),
                                                         model->obs_dim);
}

// A fixed sample of (at most 5,000) dataset transitions, for comparison with the policy's.
void compare_on_data(dynamics::ProbabilisticEnsemble& model, const data::Dataset& d, at::Generator& gen,
                     ModelCheck& c) {
  const std::int64_t n = std::min<std::int64_t>(d.size(), 5000);
  auto idx = torch::randperm(d.size(), gen, torch::kLong).narrow(0, 0, n);
  auto all = [&](const std::vector<float>& v, int k) {
    return nn::to_device(
        torch::from_blob(const_cast<float*>(v.data()), {d.size(), k}, torch::kFloat).index_select(0, idx));
  };
  const int od = d.obs_dim, ad = d.act_dim;
  auto dO = all(d.observations, od), dA = all(d.actions, ad), dN = all(d.next_observations, od),
       dR = all(d.rewards, 1);
  auto dst = model->mean_step(dO, dA);
  c.rmse_data = column_rmse(torch::cat({dst.next_obs - dN, dst.reward - dR}, 1));
  c.penalty_data = dst.penalty.mean().item<double>();
  c.penalty_obs_data = obs_penalty(model, dO, dA).mean().item<double>();
}

// One step: real terminal transitions, those the model's next state flags too, and its false flags.
void count_terminals(const torch::Tensor& flags, const std::vector<bool>& term, ModelCheck& c) {
  for (std::size_t t = 0; t < term.size(); ++t) {
    const bool f = flags[static_cast<std::int64_t>(t)][0].item<float>() > 0.5f;
    if (term[t]) {
      ++c.real_terminals;
      if (f) ++c.caught_terminals;
    } else if (f) {
      ++c.false_terminals;
    }
  }
}

// Open loop: from every state, the real actions replayed for h steps in the model.
void open_loop_windows(const envs::TaskSpec& task, dynamics::ProbabilisticEnsemble& model,
                       const torch::Tensor& O, const torch::Tensor& A, const std::vector<bool>& term,
                       int horizon, ModelCheck& c) {
  const auto T = static_cast<std::int64_t>(term.size());
  for (std::int64_t t = 0; t < T; ++t) {
    const std::int64_t end = std::min<std::int64_t>(T, t + horizon);
    bool real_fall = false;
    for (std::int64_t u = t; u < end; ++u) real_fall = real_fall || term[u];
    if (end - t < horizon && !real_fall) continue;  // window cut by truncation: not informative
    ++c.windows;
    auto s = O.narrow(0, t, 1);
    bool model_fall = false;
    for (std::int64_t u = t; u < end && !model_fall; ++u) {
      s = model->mean_step(s, A.narrow(0, u, 1)).next_obs;
      model_fall = rl::terminal_flags(task, s)[0][0].item<float>() > 0.5f;
    }
    if (real_fall) {
      ++c.windows_real_fall;
      if (model_fall) ++c.windows_model_fall;
    } else if (model_fall) {
      ++c.windows_model_fall_no_real;
    }
  }
}

// The policy in the real environment from 20 dataset states (qpos, qvel, and
// mocap poses where the task has them) instead of reset states.
void runs_from_data(envs::Env& env, const data::Dataset& d, at::Generator& gen,
                    const std::function<std::vector<double>(const std::vector<double>&)>& act_of,
                    std::uint64_t seed, ModelCheck& c) {
  auto pick = torch::randperm(d.size(), gen, torch::kLong).narrow(0, 0, std::min<std::int64_t>(d.size(), 20));
  for (std::int64_t k = 0; k < pick.size(0); ++k) {
    const std::int64_t i = pick[k].item<std::int64_t>();
    env.reset(core::stream_seed(seed, core::streams::model_check_from_data, static_cast<std::uint64_t>(k)));
    env.set_state(std::span<const double>(
                      std::vector<double>(d.qpos.begin() + i * d.nq, d.qpos.begin() + (i + 1) * d.nq)),
                  std::span<const double>(
                      std::vector<double>(d.qvel.begin() + i * d.nv, d.qvel.begin() + (i + 1) * d.nv)));
    if (d.has_mocap() && d.nmocap == env.nmocap()) {  // manipulation: the state outside qpos too
      const int w = 7 * d.nmocap;
      env.set_mocap(std::vector<double>(d.mocap.begin() + i * w, d.mocap.begin() + (i + 1) * w));
    }
    auto o = env.observe();
    int len = 0;
    double ret = 0;
    while (len < c.from_data_cap) {
      auto r = env.step(act_of(o));
      ++len;
      ret += r.reward;
      o = r.obs;
      if (r.terminated || r.truncated) break;
    }
    c.from_data_lengths.push_back(len);
    c.from_data_returns.push_back(ret);
  }
}
}  // namespace

ModelCheck check_model(const envs::TaskSpec& task, dynamics::ProbabilisticEnsemble& model,
                       nn::TanhGaussianActor& actor, const data::Dataset& d, int episodes, int horizon,
                       std::uint64_t seed) {
  require(episodes > 0, "model check episodes", "> 0", std::to_string(episodes));
  require(horizon > 0, "model check horizon", "> 0", std::to_string(horizon));
  require(d.size() > 0, "model check dataset", "at least one transition", "none");
  torch::NoGradGuard ng;
  model->eval();
  actor->eval();
  envs::Env env(task);
  require(env.obs_dim() == model->obs_dim && env.act_dim() == model->act_dim, "model check",
          "a model of " + task.name + "'s dimensions (obs " + std::to_string(env.obs_dim()) + ", act " +
              std::to_string(env.act_dim()) + ")",
          "obs " + std::to_string(model->obs_dim) + ", act " + std::to_string(model->act_dim));
  ModelCheck c;
  c.episodes = episodes;
  c.horizon = horizon;
  const int ad = env.act_dim();
  auto act_of = [&](const std::vector<double>& o) {  // the policy's deterministic action for one state
    auto a = nn::host(actor->deterministic(rows_of({o}))).contiguous();
    return std::vector<double>(a.data_ptr<float>(), a.data_ptr<float>() + ad);
  };
  std::vector<torch::Tensor> errs, pens, pens_obs, rr, rm;
  double ret_sum = 0, len_sum = 0;
  for (int e = 0; e < episodes; ++e) {
    std::vector<std::vector<double>> obs, act, next;
    std::vector<double> rew;
    std::vector<bool> term;
    auto o =
        env.reset(core::stream_seed(seed, core::streams::model_check_episode, static_cast<std::uint64_t>(e)));
    double ret = 0;
    while (true) {
      auto a = act_of(o);
      auto r = env.step(a);
      obs.push_back(o);
      act.push_back(a);
      next.push_back(r.obs);
      rew.push_back(r.reward);
      term.push_back(r.terminated);
      ret += r.reward;
      o = r.obs;
      if (r.terminated || r.truncated) break;
    }
    ret_sum += ret;
    c.real_lengths.push_back(static_cast<int>(obs.size()));
    c.real_returns.push_back(ret);
    replay_in_model(task, model, actor, obs.front(),
                    std::min<int>(env.spec().max_episode_steps, static_cast<int>(obs.size()) + 100), c);
    len_sum += static_cast<double>(obs.size());
    auto O = rows_of(obs), A = rows_of(act), N = rows_of(next);
    auto R =
        nn::to_device(torch::from_blob(rew.data(), {static_cast<std::int64_t>(rew.size()), 1}, torch::kDouble)
                          .to(torch::kFloat));
    auto st = model->mean_step(O, A);
    errs.push_back(torch::cat({st.next_obs - N, st.reward - R}, 1));
    pens.push_back(st.penalty);
    pens_obs.push_back(obs_penalty(model, O, A));
    rr.push_back(R);
    rm.push_back(st.reward);
    count_terminals(rl::terminal_flags(task, st.next_obs), term, c);
    open_loop_windows(task, model, O, A, term, horizon, c);
  }
  c.mean_return = ret_sum / episodes;
  c.mean_length = len_sum / episodes;
  auto err = torch::cat(errs, 0);
  c.transitions = err.size(0);
  c.rmse_policy = column_rmse(err);
  c.penalty_policy = torch::cat(pens, 0).mean().item<double>();
  c.penalty_obs_policy = torch::cat(pens_obs, 0).mean().item<double>();
  c.reward_real = torch::cat(rr, 0).mean().item<double>();
  c.reward_model = torch::cat(rm, 0).mean().item<double>();
  auto gen = at::detail::createCPUGenerator(core::stream_seed(seed, core::streams::model_check_sample));
  compare_on_data(model, d, gen, c);
  if (d.has_infos()) runs_from_data(env, d, gen, act_of, seed, c);
  return c;
}

ModelCheck check_candidate_policy(const dynamics::CandidateSet& set, int index,
                                  const std::string& policy_file, const data::Dataset& d, int episodes,
                                  int horizon, std::uint64_t seed) {
  auto actor = rl::load_actor_file(policy_file, set.obs_dim, set.act_dim);
  auto model = dynamics::load_model(set, index);
  return check_model(envs::task_spec(set.task), model, actor, d, episodes, horizon, seed);
}

}  // namespace boms::campaign
