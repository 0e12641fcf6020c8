#include "distance/model_distance.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "envs/task.hpp"
#include "nn/device_tensor.hpp"

namespace boms::distance {

StackedModels::StackedModels(const std::vector<dynamics::ProbabilisticEnsemble>& models) {
  require(!models.empty(), "StackedModels", "at least one model", "none");
  n_ = static_cast<int>(models.size());
  k_ = models[0]->members;
  od_ = models[0]->obs_dim;
  ad_ = models[0]->act_dim;
  const std::size_t layers = models[0]->layers.size();
  for (const auto& m : models)
    require(m->members == k_ && m->obs_dim == od_ && m->act_dim == ad_ && m->layers.size() == layers,
            "StackedModels", "models of one architecture", "a different one");
  torch::NoGradGuard ng;
  for (std::size_t l = 0; l < layers; ++l) {
    std::vector<torch::Tensor> ws, bs;
    for (const auto& m : models) {
      ws.push_back(m->layers[l]->weight.detach());
      bs.push_back(m->layers[l]->bias.detach());
    }
    w_.push_back(torch::cat(ws, 0));
    b_.push_back(torch::cat(bs, 0));
  }
  std::vector<torch::Tensor> mx, mn, mu, sd, el;
  for (const auto& m : models) {
    mx.push_back(m->max_logvar.detach().unsqueeze(0));
    mn.push_back(m->min_logvar.detach().unsqueeze(0));
    mu.push_back(m->scaler_mean.view({1, 1, -1}));
    sd.push_back(m->scaler_std.view({1, 1, -1}));
    el.push_back(m->elite_index.unsqueeze(0));
  }
  max_lv_ = torch::cat(mx, 0);
  min_lv_ = torch::cat(mn, 0);
  mean_ = torch::cat(mu, 0);
  std_ = torch::cat(sd, 0);
  elites_ = torch::cat(el, 0);
}

std::pair<torch::Tensor, torch::Tensor> StackedModels::predict(int first, int count, const torch::Tensor& obs,
                                                               const torch::Tensor& act) const {
  torch::NoGradGuard ng;
  const auto s = obs.size(0);
  auto in = torch::cat({obs, act}, 1).unsqueeze(0);                              // [1, S, in]
  auto x = (in - mean_.narrow(0, first, count)) / std_.narrow(0, first, count);  // [count, S, in]
  x = x.unsqueeze(1).expand({count, k_, s, x.size(2)}).reshape({count * k_, s, x.size(2)});
  for (std::size_t l = 0; l < w_.size(); ++l) {
    x = torch::baddbmm(b_[l].narrow(0, first * k_, count * k_), x, w_[l].narrow(0, first * k_, count * k_));
    if (l + 1 < w_.size()) x = torch::silu(x);
  }
  const int out = od_ + 1;
  x = x.view({count, k_, s, 2 * out});
  auto mean = x.narrow(3, 0, out);
  auto logvar = x.narrow(3, out, out);
  auto mx = max_lv_.narrow(0, first, count), mn = min_lv_.narrow(0, first, count);  // [c, 1, 1, out]
  logvar = mx - torch::softplus(mx - logvar);
  logvar = mn + torch::softplus(logvar - mn);
  return {mean, logvar};
}

CommonNoise CommonNoise::draw(int states, int out_dim, torch::Generator& gen) {
  return {nn::rand({states}, gen), nn::randn({states, out_dim}, gen)};  // drawn on the host, on the device
}

std::pair<torch::Tensor, torch::Tensor> sample_step(const StackedModels& m, int first, int count,
                                                    const torch::Tensor& obs, const torch::Tensor& act,
                                                    const CommonNoise& noise) {
  auto [mean, logvar] = m.predict(first, count, obs, act);  // [c, K, S, out]
  const auto s = obs.size(0);
  const auto e = m.elites().size(1);
  auto slot = (noise.u * e).floor().clamp_max(e - 1).to(torch::kLong);  // [S]
  auto el = m.elites().narrow(0, first, count);                         // [c, E]
  auto member = el.index_select(1, slot);                               // [c, S]
  auto idx = member.view({count, 1, s, 1}).expand({count, 1, s, mean.size(3)});
  auto mu = mean.gather(1, idx).squeeze(1);  // [c, S, out]
  auto sd = (0.5 * logvar).exp().gather(1, idx).squeeze(1);
  auto sample = mu + sd * noise.eps.unsqueeze(0);
  const int od = static_cast<int>(obs.size(1));
  return {obs.unsqueeze(0) + sample.narrow(2, 0, od), sample.select(2, od)};
}

Eigen::MatrixXd distance_matrix(const StackedModels& models, const torch::Tensor& states,
                                const ActionsOf& actions_of, const DistanceConfig& cfg, std::uint64_t seed,
                                const torch::Tensor& prev) {
  require(cfg.rollout_length <= 1, "distance_matrix", "one-step distances (rollout_length 1)",
          "rollout_length " + std::to_string(cfg.rollout_length));
  torch::NoGradGuard ng;
  const int n = models.size();
  const auto s = states.size(0);
  const int od = static_cast<int>(states.size(1));
  auto gen = nn::make_generator(seed);
  const CommonNoise noise = CommonNoise::draw(static_cast<int>(s), od + 1, gen);  // distance_row's first draw
  const auto a = actions_of(states, prev);
  std::vector<torch::Tensor> obs, rew;
  for (int first = 0; first < n; first += cfg.chunk) {
    const int count = std::min(cfg.chunk, n - first);
    auto [no, r] = sample_step(models, first, count, states, a, noise);
    obs.push_back(no);
    rew.push_back(r);
  }
  const auto all_obs = torch::cat(obs), all_rew = torch::cat(rew);  // [N, S, od], [N, S]
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(n, n);
  for (int j = 0; j < n; ++j) {
    auto ds = all_obs - all_obs[j].unsqueeze(0), dr = all_rew - all_rew[j].unsqueeze(0);
    torch::Tensor v = cfg.kind == DistanceKind::paper
                          ? (ds.norm(2, {2}) + cfg.alpha * dr.abs()).mean(1)
                          : (ds.pow(2).sum(2) + cfg.alpha * cfg.alpha * dr.pow(2)).mean(1).sqrt();
    v = nn::host(v.to(torch::kDouble)).contiguous();
    for (int k = 0; k < n; ++k) d(j, k) = v.data_ptr<double>()[k];
    d(j, j) = 0.0;
  }
  return d;
}

Eigen::VectorXd distance_row(const StackedModels& models, int selected, const torch::Tensor& states,
                             const ActionsOf& actions_of, const DistanceConfig& cfg, std::uint64_t seed,
                             const torch::Tensor& prev) {
  require(selected >= 0 && selected < models.size(), "distance_row", "a candidate index in range",
          std::to_string(selected));
  torch::NoGradGuard ng;
  const int n = models.size(), l = std::max(cfg.rollout_length, 1);
  const auto s = states.size(0);
  const int od = static_cast<int>(states.size(1));
  auto gen = nn::make_generator(seed);
  std::vector<CommonNoise> noise;
  for (int h = 0; h < l; ++h) noise.push_back(CommonNoise::draw(static_cast<int>(s), od + 1, gen));
  // The selected model's trajectory under pi_t, and its actions at every
  // step; a0, pi_t's actions at the states, is every model's first step.
  std::vector<torch::Tensor> ref_obs, ref_rew;
  torch::Tensor a0;
  {
    auto o = states;
    auto p = prev;
    for (int h = 0; h < l; ++h) {
      auto a = actions_of(o, p);
      if (h == 0) a0 = a;
      auto [no, r] = sample_step(models, selected, 1, o, a, noise[h]);
      ref_obs.push_back(no[0]);
      ref_rew.push_back(r[0]);
      o = no[0];
      p = a;
    }
  }
  Eigen::VectorXd row(n);
  for (int first = 0; first < n; first += cfg.chunk) {
    const int count = std::min(cfg.chunk, n - first);
    torch::Tensor acc = torch::zeros({count}, nn::options());
    auto o = states.unsqueeze(0).expand({count, s, od}).contiguous();  // each model follows its own rollout
    std::vector<torch::Tensor> last(count, a0);                        // each model's previous action
    for (int h = 0; h < l; ++h) {
      torch::Tensor no, r;
      if (h == 0) {
        std::tie(no, r) = sample_step(models, first, count, states, a0, noise[h]);
      } else {  // multi-step: model c continues from its own state with pi_t's action there
        std::vector<torch::Tensor> nos, rs;
        for (int c = 0; c < count; ++c) {
          auto a = actions_of(o[c], last[c]);
          last[c] = a;
          auto [n1, r1] = sample_step(models, first + c, 1, o[c], a, noise[h]);
          nos.push_back(n1[0]);
          rs.push_back(r1[0]);
        }
        no = torch::stack(nos);
        r = torch::stack(rs);
      }
      auto ds = no - ref_obs[h].unsqueeze(0), dr = r - ref_rew[h].unsqueeze(0);
      if (cfg.kind == DistanceKind::paper)
        acc += (ds.norm(2, {2}) + cfg.alpha * dr.abs()).mean(1);
      else
        acc += (ds.pow(2).sum(2) + cfg.alpha * cfg.alpha * dr.pow(2)).mean(1);
      o = no;
    }
    acc = acc / l;
    if (cfg.kind == DistanceKind::rms) acc = acc.sqrt();
    auto a = nn::host(acc.to(torch::kDouble)).contiguous();
    for (int c = 0; c < count; ++c) row[first + c] = a.data_ptr<double>()[c];
  }
  row[selected] = 0.0;
  return row;
}

double pair_distance(dynamics::ProbabilisticEnsemble a, dynamics::ProbabilisticEnsemble b,
                     const torch::Tensor& states, const ActionsOf& actions_of, const DistanceConfig& cfg,
                     std::uint64_t seed, const torch::Tensor& prev) {
  torch::NoGradGuard ng;
  const int l = std::max(cfg.rollout_length, 1);
  const auto s = states.size(0);
  const int od = static_cast<int>(states.size(1));
  auto gen = nn::make_generator(seed);
  std::vector<CommonNoise> noise;
  for (int h = 0; h < l; ++h) noise.push_back(CommonNoise::draw(static_cast<int>(s), od + 1, gen));
  // Plain per-model sampling with the same common numbers, written independently of StackedModels.
  auto step = [&](dynamics::ProbabilisticEnsemble& m, const torch::Tensor& o, const torch::Tensor& p,
                  const CommonNoise& nz) {
    auto act = actions_of(o, p);
    auto [mean, logvar] = m->predict_members(o, act);  // [K, S, out]
    auto e = m->elite_index.size(0);
    auto slot = (nz.u * e).floor().clamp_max(e - 1).to(torch::kLong);
    auto member = m->elite_index.index_select(0, slot);
    auto rows = torch::arange(s, torch::TensorOptions(torch::kLong).device(mean.device()));
    auto mu = mean.index({member, rows}), sd = (0.5 * logvar).exp().index({member, rows});
    auto sample = mu + sd * nz.eps;
    return std::make_tuple(o + sample.narrow(1, 0, od), sample.select(1, od), act);
  };
  double total = 0;
  auto oa = states, ob = states;
  auto pa = prev, pb = prev;
  for (int h = 0; h < l; ++h) {
    auto [na, ra, aa] = step(a, oa, pa, noise[h]);
    auto [nb, rb, ab] = step(b, ob, pb, noise[h]);
    pa = aa;
    pb = ab;
    auto ds = na - nb, dr = ra - rb;
    if (cfg.kind == DistanceKind::paper)
      total += (ds.norm(2, {1}) + cfg.alpha * dr.abs()).mean().item<double>();
    else
      total += (ds.pow(2).sum(1) + cfg.alpha * cfg.alpha * dr.pow(2)).mean().item<double>();
    oa = na;
    ob = nb;
  }
  total /= l;
  return cfg.kind == DistanceKind::rms ? std::sqrt(total) : total;
}

double weight_distance(const dynamics::ProbabilisticEnsemble& a, const dynamics::ProbabilisticEnsemble& b) {
  torch::NoGradGuard ng;
  auto pa = a->parameters(), pb = b->parameters();
  require(pa.size() == pb.size(), "weight_distance", "models of one architecture",
          "different parameter lists");
  double sq = 0;
  for (std::size_t i = 0; i < pa.size(); ++i) sq += (pa[i] - pb[i]).pow(2).sum().item<double>();
  return std::sqrt(sq);
}

ActionsOf actor_actions(nn::TanhGaussianActor actor, std::uint64_t seed) {
  // The same states always get the same actions within one row: draws come from a
  // generator re-seeded per call, so the row does not depend on evaluation order.
  nn::to_device(*actor);
  return [actor, seed](const torch::Tensor& obs, const torch::Tensor&) mutable {
    torch::NoGradGuard ng;
    auto gen = nn::make_generator(seed);
    return actor->sample(nn::to_device(obs), gen).action;
  };
}

ActionsOf uniform_actions(int act_dim, std::uint64_t seed) {
  return [act_dim, seed](const torch::Tensor& obs, const torch::Tensor&) {
    auto gen = nn::make_generator(seed);
    return nn::rand({obs.size(0), act_dim}, gen, obs.device()) * 2 - 1;
  };
}

torch::Tensor rollout_states(const dynamics::ProbabilisticEnsemble& m, const torch::Tensor& starts,
                             const ActionsOf& actions_of, int steps, const envs::TaskSpec& task,
                             std::uint64_t seed, const torch::Tensor& start_prev,
                             torch::Tensor* visited_prev) {
  torch::NoGradGuard ng;
  require(steps > 0, "rollout_states: steps", "> 0", std::to_string(steps));
  const auto& id = task;
  auto gen = nn::make_generator(seed);
  auto model = m;  // shared module; step() does not change it
  std::vector<torch::Tensor> visited, visited_p;
  auto obs = nn::to_device(starts).clone();
  auto prev = start_prev.defined() ? nn::to_device(start_prev).clone() : torch::Tensor();
  for (int t = 0; t < steps && obs.size(0) > 0; ++t) {
    visited.push_back(obs);
    const auto a = actions_of(obs, prev);
    visited_p.push_back(prev.defined() ? prev : torch::zeros_like(a));
    auto st = model->step(obs, a, gen, false);
    auto next = nn::host(st.next_obs).contiguous();  // the terminal rule reads the host copy
    std::vector<std::int64_t> alive;
    std::vector<double> row(next.size(1));
    const float* p = next.data_ptr<float>();
    for (std::int64_t i = 0; i < next.size(0); ++i) {
      for (std::size_t k = 0; k < row.size(); ++k) row[k] = p[i * row.size() + k];
      if (!envs::is_terminal_obs(id, row.data(), static_cast<int>(row.size()))) alive.push_back(i);
    }
    const auto keep = nn::to_device(torch::tensor(alive, torch::kLong));
    obs = st.next_obs.index_select(0, keep);
    prev = a.index_select(0, keep);
  }
  if (visited_prev) *visited_prev = torch::cat(visited_p, 0);
  return torch::cat(visited, 0);
}

Eigen::MatrixXd fixed_policy_matrix(const std::vector<dynamics::ProbabilisticEnsemble>& models,
                                    const StackedModels& stacked, const torch::Tensor& starts,
                                    const ActionsOf& actions_of, int steps, const envs::TaskSpec& task,
                                    const DistanceConfig& cfg, std::uint64_t seed,
                                    const torch::Tensor& start_prev) {
  const int n = stacked.size();
  require(static_cast<int>(models.size()) == n, "fixed_policy_matrix", std::to_string(n) + " models",
          std::to_string(models.size()));
  Eigen::MatrixXd d(n, n);
  for (int i = 0; i < n; ++i) {
    torch::Tensor prev;
    auto states = rollout_states(
        models[i], starts, actions_of, steps, task,
        core::stream_seed(seed, core::streams::fixed_policy_rollout, static_cast<std::uint64_t>(i)),
        start_prev, &prev);
    d.row(i) =
        distance_row(stacked, i, states, actions_of, cfg,
                     core::stream_seed(seed, core::streams::fixed_policy_row, static_cast<std::uint64_t>(i)),
                     prev)
            .transpose();
  }
  return d;
}

double min_kernel_eigenvalue(const Eigen::MatrixXd& d, double l) {
  Eigen::MatrixXd s = 0.5 * (d + d.transpose());
  Eigen::MatrixXd k = (-s.array().square() / (2 * l * l)).exp().matrix();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(k, Eigen::EigenvaluesOnly);
  return es.eigenvalues().minCoeff();
}

}  // namespace boms::distance
