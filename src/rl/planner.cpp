#include "rl/planner.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "envs/env.hpp"
#include "nn/device_tensor.hpp"
#include "nn/serialize.hpp"
#include "rl/mopo.hpp"

namespace boms::rl {

std::string planner_settings(const PlannerConfig& c) {
  std::string h;
  for (int x : c.hidden) h += std::to_string(x) + ",";
  return "planner H=" + std::to_string(c.horizon) + " N=" + std::to_string(c.population) +
         " sigma=" + std::to_string(c.sigma) + " kappa=" + std::to_string(c.kappa) +
         " beta=" + std::to_string(c.beta) + " penalty=" + std::to_string(c.penalty) + " hidden=" + h +
         " prior_updates=" + std::to_string(c.prior_updates) +
         " prior_batch=" + std::to_string(c.prior_batch) + " prior_lr=" + std::to_string(c.prior_lr) +
         " value_horizon=" + std::to_string(c.value_horizon) +
         " value_gamma=" + std::to_string(c.value_gamma) + " fqe_rows=" + std::to_string(c.fqe_rows) +
         // named only when set, so that the planners of earlier versions keep their cache keys
         (c.prior_top < 1 ? " prior_top=" + std::to_string(c.prior_top) : std::string());
}

PlannerPriorImpl::PlannerPriorImpl(int od, int ad, std::vector<int> h)
    : obs_dim(od), act_dim(ad), hidden(std::move(h)) {
  bc = register_module("bc", nn::Mlp(od + ad, hidden, ad));
  v = register_module("v", nn::Mlp(od, hidden, 1));
  obs_mean = register_buffer("obs_mean", torch::zeros({od}, nn::options()));
  obs_std = register_buffer("obs_std", torch::ones({od}, nn::options()));
  value_scale = register_buffer("value_scale", torch::ones({1}, nn::options()));
}

torch::Tensor PlannerPriorImpl::prior_logit(const torch::Tensor& obs, const torch::Tensor& prev_action) {
  return bc->forward(torch::cat({(obs - obs_mean) / obs_std, prev_action}, -1));
}

torch::Tensor PlannerPriorImpl::prior_action(const torch::Tensor& obs, const torch::Tensor& prev_action) {
  return torch::tanh(prior_logit(obs, prev_action));
}

torch::Tensor PlannerPriorImpl::value(const torch::Tensor& obs) {
  return v->forward((obs - obs_mean) / obs_std).squeeze(-1) * value_scale;
}

std::vector<char> continues_previous(const data::Dataset& d) {
  const auto n = d.size();
  const int od = d.obs_dim;
  std::vector<char> c(n, 0);
  for (std::int64_t t = 1; t < n; ++t) {
    if (d.terminals[t - 1] || (!d.timeouts.empty() && d.timeouts[t - 1])) continue;
    bool same = true;
    for (int j = 0; j < od && same; ++j)
      same = std::abs(d.next_observations[(t - 1) * od + j] - d.observations[t * od + j]) <= 1e-6f;
    c[t] = same;
  }
  return c;
}

torch::Tensor previous_actions(const data::Dataset& d) {
  const auto n = d.size();
  auto prev = torch::zeros({n, d.act_dim}, nn::options());
  if (n < 2) return prev;
  auto act = nn::to_device(
      torch::from_blob(const_cast<float*>(d.actions.data()), {n, d.act_dim}, torch::kFloat).clamp(-1, 1));
  const auto cont = continues_previous(d);
  std::vector<float> mask(cont.begin(), cont.end());  // 1 where the row continues the previous one
  auto cmask = nn::to_device(torch::tensor(mask));
  prev.narrow(0, 1, n - 1).copy_(act.narrow(0, 0, n - 1) * cmask.narrow(0, 1, n - 1).unsqueeze(1));
  return prev;
}

std::vector<double> truncated_returns(const data::Dataset& d, int horizon, double gamma) {
  require(horizon >= 1 && gamma > 0 && gamma <= 1, "truncated returns", "horizon >= 1 and gamma in (0, 1]",
          std::to_string(horizon) + ", " + std::to_string(gamma));
  const auto n = d.size();
  const auto cont = continues_previous(d);
  std::vector<double> g(n, 0.0);
  for (std::int64_t t = 0; t < n; ++t) {
    double sum = 0, w = 1;
    for (std::int64_t k = t; k < n && k < t + horizon; ++k) {
      if (k > t && !cont[k]) break;  // the next row starts another episode
      sum += w * d.rewards[k];
      w *= gamma;
      if (d.terminals[k]) break;
    }
    g[t] = sum;
  }
  return g;
}

std::vector<std::int64_t> top_episode_rows(const data::Dataset& d, double fraction) {
  require(fraction > 0 && fraction <= 1, "planner prior_top", "a share of episodes in (0, 1]",
          std::to_string(fraction));
  const auto n = d.size();
  const auto cont = continues_previous(d);
  std::vector<std::pair<std::int64_t, std::int64_t>> episodes;  // [first, end) rows
  std::vector<double> returns;
  for (std::int64_t t = 0; t < n; ++t) {
    if (t == 0 || !cont[t]) {
      episodes.push_back({t, t});
      returns.push_back(0.0);
    }
    episodes.back().second = t + 1;
    returns.back() += d.rewards[t];
  }
  std::vector<std::size_t> order(episodes.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return returns[a] > returns[b]; });
  const auto keep =
      std::min(order.size(), static_cast<std::size_t>(std::ceil(fraction * order.size() - 1e-9)));
  std::vector<char> kept(episodes.size(), 0);
  for (std::size_t k = 0; k < std::max<std::size_t>(keep, 1); ++k) kept[order[k]] = 1;
  std::vector<std::int64_t> rows;
  for (std::size_t e = 0; e < episodes.size(); ++e)
    if (kept[e])
      for (std::int64_t t = episodes[e].first; t < episodes[e].second; ++t) rows.push_back(t);
  return rows;
}

PlannerPrior train_planner_prior(const data::Dataset& d, const PlannerConfig& cfg, std::uint64_t seed,
                                 PlannerPriorReport* report) {
  const auto n = d.size();
  require(n > 1, "planner prior", "a dataset of at least 2 rows", std::to_string(n) + " rows");
  const int od = d.obs_dim, ad = d.act_dim;
  auto gen = nn::make_generator(seed);
  PlannerPrior p(od, ad, cfg.hidden);
  p->bc->reset(gen);
  p->v->reset(gen);
  auto obs = nn::to_device(
      torch::from_blob(const_cast<float*>(d.observations.data()), {n, od}, torch::kFloat).clone());
  auto act = nn::to_device(
      torch::from_blob(const_cast<float*>(d.actions.data()), {n, ad}, torch::kFloat).clamp(-1, 1));
  const auto prev = previous_actions(d);
  const auto g = truncated_returns(d, cfg.value_horizon, cfg.value_gamma);
  auto target = nn::to_device(torch::tensor(std::vector<float>(g.begin(), g.end())));
  {
    torch::NoGradGuard ng;
    p->obs_mean.copy_(obs.mean(0));
    auto sd = obs.std(0);
    p->obs_std.copy_(torch::where(sd < 1e-6, torch::ones_like(sd), sd));
    const double s = std::max(target.abs().max().item<double>(), 1e-6);
    p->value_scale.fill_(s);
  }
  auto scaled = target / p->value_scale;
  // Filtered BC: the prior's minibatches from the best episodes' rows, the value's from every row.
  const bool filtered = cfg.prior_top < 1;
  torch::Tensor bc_rows;
  if (filtered) {
    const auto rows = top_episode_rows(d, cfg.prior_top);
    bc_rows = nn::to_device(torch::tensor(rows, torch::kLong));
  }
  torch::optim::Adam opt(p->parameters(), torch::optim::AdamOptions(cfg.prior_lr));
  double bc_loss = 0, v_loss = 0;
  for (int u = 0; u < cfg.prior_updates; ++u) {
    auto idx = nn::randint(n, {cfg.prior_batch}, gen, obs.device());
    auto o = obs.index_select(0, idx);
    auto bidx =
        filtered ? bc_rows.index_select(0, nn::randint(bc_rows.size(0), {cfg.prior_batch}, gen, obs.device()))
                 : idx;
    auto a_hat = p->prior_action(obs.index_select(0, bidx), prev.index_select(0, bidx));
    auto lb = (a_hat - act.index_select(0, bidx)).pow(2).mean();
    auto lv = (p->v->forward((o - p->obs_mean) / p->obs_std).squeeze(-1) - scaled.index_select(0, idx))
                  .pow(2)
                  .mean();
    opt.zero_grad();
    (lb + lv).backward();
    opt.step();
    bc_loss = lb.item<double>();
    v_loss = lv.item<double>();
  }
  if (report) *report = {bc_loss, v_loss, p->value_scale.item<double>(), n, filtered ? bc_rows.size(0) : n};
  return p;
}

void save_planner_prior(PlannerPrior& p, const std::string& path, const std::string& settings) {
  std::string hidden;
  for (int h : p->hidden) hidden += (hidden.empty() ? "" : ",") + std::to_string(h);
  nn::save_module(*p, path,
                  {{"kind", "planner-prior"},
                   {"obs_dim", std::to_string(p->obs_dim)},
                   {"act_dim", std::to_string(p->act_dim)},
                   {"hidden", hidden},
                   {"settings", settings}});
}

PlannerPrior load_planner_prior(const std::string& path, int od, int ad) {
  auto meta = nn::read_metadata(path);
  if (meta["kind"] != "planner-prior")
    throw InputError(path, "a planner prior (metadata kind planner-prior)", "kind '" + meta["kind"] + "'");
  if (meta["obs_dim"] != std::to_string(od) || meta["act_dim"] != std::to_string(ad))
    throw InputError(path, "a prior for dims " + std::to_string(od) + "/" + std::to_string(ad),
                     meta["obs_dim"] + "/" + meta["act_dim"]);
  std::vector<int> hidden;
  std::string h = meta["hidden"];
  for (std::size_t s = 0; s < h.size();) {
    auto e = h.find(',', s);
    if (e == std::string::npos) e = h.size();
    const std::string w = h.substr(s, e - s);
    std::size_t used = 0;
    int x = 0;
    try {
      x = std::stoi(w, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != w.size() || x < 1 || x > 65536)
      throw InputError(path + ": metadata hidden", "comma-separated layer widths in [1, 65536]",
                       "'" + h + "'");
    hidden.push_back(x);
    s = e + 1;
  }
  if (hidden.empty()) throw InputError(path + ": metadata hidden", "at least one layer width", "none");
  PlannerPrior p(od, ad, hidden);
  nn::load_module(*p, path);
  return p;
}

// ------------------------------------------------------------ planning models

EnsembleModel::EnsembleModel(dynamics::ProbabilisticEnsemble model) : model_(std::move(model)) {
  torch::NoGradGuard ng;
  nn::to_device(*model_);
  const auto elites = model_->elites();
  auto idx =
      nn::to_device(torch::tensor(std::vector<std::int64_t>(elites.begin(), elites.end()), torch::kLong));
  for (auto& l : model_->layers) {
    weights_.push_back(l->weight.index_select(0, idx).contiguous());
    biases_.push_back(l->bias.index_select(0, idx).contiguous());
  }
}

void EnsembleModel::step(const torch::Tensor& obs, const torch::Tensor& act, torch::Tensor& next,
                         torch::Tensor& reward, torch::Tensor& uncertainty) const {
  auto x = model_->standardize(torch::cat({obs, act}, -1));
  for (std::size_t l = 0; l < weights_.size(); ++l) {
    x = torch::baddbmm(biases_[l], x, weights_[l]);
    if (l + 1 < weights_.size()) x = torch::silu(x);
  }
  const int od = model_->obs_dim, out = od + 1;
  auto mean = x.narrow(2, 0, out);
  auto logvar = x.narrow(2, out, out);
  logvar = model_->max_logvar - torch::softplus(model_->max_logvar - logvar);
  logvar = model_->min_logvar + torch::softplus(logvar - model_->min_logvar);
  next = obs + mean.narrow(2, 0, od);
  reward = mean.select(2, od);
  uncertainty = (0.5 * logvar).exp().norm(2, {2});
}

struct TrueDynamics::Impl {
  std::unique_ptr<envs::Env> env;
  int nq = 0, nv = 0;
};

TrueDynamics::TrueDynamics(const envs::TaskSpec& task) : impl_(std::make_unique<Impl>()) {
  impl_->env = std::make_unique<envs::Env>(task);
  impl_->nq = impl_->env->nq();
  impl_->nv = impl_->env->nv();
  od_ = impl_->env->obs_dim();
  ad_ = impl_->env->act_dim();
  require(od_ == impl_->nq + impl_->nv, "true dynamics of " + task.name,
          "an observation that is [qpos, qvel]",
          std::to_string(od_) + " observation dims for nq + nv = " + std::to_string(impl_->nq + impl_->nv));
}

TrueDynamics::~TrueDynamics() = default;

void TrueDynamics::step(const torch::Tensor& obs, const torch::Tensor& act, torch::Tensor& next,
                        torch::Tensor& reward, torch::Tensor& uncertainty) const {
  const auto E = obs.size(0), M = obs.size(1);
  auto o = nn::host(obs.reshape({E * M, od_})).to(torch::kDouble).contiguous();  // MuJoCo steps on the host
  auto a = nn::host(act.reshape({E * M, ad_})).to(torch::kDouble).contiguous();
  auto n = torch::empty({E * M, od_}, torch::kDouble);
  auto r = torch::empty({E * M}, torch::kDouble);
  const double* po = o.data_ptr<double>();
  const double* pa = a.data_ptr<double>();
  auto& env = *impl_->env;
  for (std::int64_t k = 0; k < E * M; ++k) {
    if (env.done() || env.elapsed_steps() > 100) env.reset(0);  // any live episode: the state is set below
    env.set_state({po + k * od_, static_cast<std::size_t>(impl_->nq)},
                  {po + k * od_ + impl_->nq, static_cast<std::size_t>(impl_->nv)});
    auto res = env.step({pa + k * ad_, static_cast<std::size_t>(ad_)});
    std::copy(res.obs.begin(), res.obs.end(), n.data_ptr<double>() + k * od_);
    r[k] = res.reward;
  }
  next = nn::to_device(n.to(torch::kFloat).reshape({E, M, od_}));
  reward = nn::to_device(r.to(torch::kFloat).reshape({E, M}));
  uncertainty = torch::zeros({E, M}, nn::options());
}

// ------------------------------------------------------------ MppiPlanner

MppiPlanner::MppiPlanner(const envs::TaskSpec& task, dynamics::ProbabilisticEnsemble model,
                         PlannerPrior prior, PlannerConfig cfg, std::uint64_t seed)
    : MppiPlanner(std::move(task), std::make_shared<EnsembleModel>(std::move(model)), std::move(prior),
                  std::move(cfg), seed) {}

MppiPlanner::MppiPlanner(const envs::TaskSpec& task, std::shared_ptr<const PlanningModel> model,
                         PlannerPrior prior, PlannerConfig cfg, std::uint64_t seed)
    : task_(&task), model_(std::move(model)), prior_(std::move(prior)), cfg_(std::move(cfg)), seed_(seed) {
  require(cfg_.horizon >= 1 && cfg_.population >= 1 && cfg_.sigma >= 0 && cfg_.kappa >= 0 && cfg_.beta >= 0 &&
              cfg_.beta <= 1 && cfg_.penalty >= 0,
          "planner settings",
          "horizon >= 1, population >= 1, sigma >= 0, kappa >= 0, beta in [0, 1], penalty >= 0",
          "H " + std::to_string(cfg_.horizon) + ", N " + std::to_string(cfg_.population));
  require(prior_->obs_dim == model_->obs_dim() && prior_->act_dim == model_->act_dim(), "planner",
          "a prior and a model of the same dims", "different dims");
  elites_ = model_->members();
  per_member_ =
      (cfg_.population + elites_ - 1) / elites_;  // the population rounded up to a multiple of the members
}

torch::Tensor MppiPlanner::plan(const torch::Tensor& obs, const torch::Tensor& prev_action,
                                const torch::Tensor& prev_plan, std::vector<torch::Generator>& gens,
                                PlanDetail* detail) {
  torch::NoGradGuard ng;
  const auto B = obs.size(0);
  const int E = elites_, P = per_member_, H = cfg_.horizon;
  const int od = model_->obs_dim(), ad = model_->act_dim();
  const auto M = B * P;  // trajectories per member
  require(static_cast<std::int64_t>(gens.size()) == B, "planner", "one generator per state",
          std::to_string(gens.size()) + " for " + std::to_string(B) + " states");
  // [E, B, P, .] flattened to [E, B * P, .]: member e's trajectories of state b.
  auto tile = [&](const torch::Tensor& x) {
    return x.unsqueeze(0).unsqueeze(2).expand({E, B, P, x.size(1)}).reshape({E, M, x.size(1)});
  };
  auto s = tile(obs);
  auto a_prev = tile(prev_action);
  torch::Tensor shifted;  // the previous plan one step on, its last action repeated: [E, M, H, ad]
  if (prev_plan.defined() && cfg_.beta > 0) {
    auto sh = torch::cat({prev_plan.narrow(1, 1, H - 1), prev_plan.narrow(1, H - 1, 1)}, 1);  // [B, H, ad]
    shifted = sh.unsqueeze(0).unsqueeze(2).expand({E, B, P, H, ad}).reshape({E, M, H, ad});
  }
  torch::Tensor eps;  // [E, M, H, ad]: row b's draws from gens[b]
  if (cfg_.sigma > 0) {
    std::vector<torch::Tensor> per_row;
    for (std::int64_t b = 0; b < B; ++b) per_row.push_back(torch::randn({E, P, H, ad}, gens[b]));
    eps = nn::to_device(torch::stack(per_row, 1).reshape({E, M, H, ad}));  // drawn on the host
  }
  auto score = torch::zeros({E, M}, nn::options());
  auto alive = torch::ones({E, M}, nn::options());
  std::vector<torch::Tensor> actions;
  for (int t = 0; t < H; ++t) {
    auto logit = prior_->prior_logit(s, a_prev);
    if (cfg_.sigma > 0) logit = logit + cfg_.sigma * eps.select(2, t);
    auto a = torch::tanh(logit);
    if (shifted.defined()) a = (1 - cfg_.beta) * a + cfg_.beta * shifted.select(2, t);
    a = a.clamp(-1, 1);
    torch::Tensor next, r, u;
    model_->step(s, a, next, r, u);
    score = score + alive * (r - cfg_.penalty * u);
    auto done = nn::to_device(terminal_flags(*task_, next.reshape({E * M, od})).reshape({E, M}));
    alive = alive * (1 - done);
    actions.push_back(a);
    s = next;
    a_prev = a;
  }
  score = score + alive * prior_->value(s.reshape({E * M, od})).reshape({E, M});
  // Over the population of each state: [B, E * P].
  auto by_state = score.reshape({E, B, P}).permute({1, 0, 2}).reshape({B, E * P});
  auto w = torch::softmax(cfg_.kappa * by_state, 1);  // kappa 0: the plain mean
  auto A = torch::stack(actions, 2)                   // [E, M, H, ad]
               .reshape({E, B, P, H, ad})
               .permute({1, 0, 2, 3, 4})
               .reshape({B, E * P, H, ad});
  if (detail) {
    detail->weights = w;
    detail->uniform = A.mean(1);
  }
  return (w.unsqueeze(-1).unsqueeze(-1) * A).sum(1);  // [B, H, ad]
}

std::vector<torch::Generator> row_generators(const core::Rng& root, std::int64_t rows) {
  std::vector<torch::Generator> g;
  for (std::int64_t b = 0; b < rows; ++b)
    g.push_back(nn::make_generator(root.derive(core::streams::row, static_cast<std::uint64_t>(b)).seed()));
  return g;
}

std::vector<torch::Generator> MppiPlanner::noise(std::uint64_t s, std::int64_t rows) const {
  return row_generators(core::Rng(seed_).derive(core::streams::planner_noise, s), rows);
}

void MppiPlanner::reset(int batch, std::uint64_t seed) {
  prev_action_ = torch::zeros({batch, model_->act_dim()}, nn::options());
  prev_plan_ = torch::Tensor();
  gens_ = noise(seed, batch);
}

torch::Tensor MppiPlanner::act(const torch::Tensor& obs, bool) {
  require(!gens_.empty() && prev_action_.size(0) == obs.size(0), "planner act",
          "reset(batch, seed) for this batch size first", std::to_string(obs.size(0)) + " rows");
  auto p = plan(nn::to_device(obs), prev_action_, prev_plan_, gens_);
  prev_plan_ = p;
  prev_action_ = p.select(1, 0).clone();
  return prev_action_;
}

torch::Tensor MppiPlanner::act_states(const torch::Tensor& obs, const torch::Tensor& prev_actions, bool,
                                      std::uint64_t seed) {
  if (prev_actions.defined())
    require(prev_actions.dim() == 2 && prev_actions.size(0) == obs.size(0) &&
                prev_actions.size(1) == model_->act_dim(),
            "planner act_states: previous actions",
            "[" + std::to_string(obs.size(0)) + ", " + std::to_string(model_->act_dim()) + "]",
            "a tensor of " + std::to_string(prev_actions.numel()) + " values");
  auto gens = noise(seed, obs.size(0));
  // In chunks of states (row k keeps generator k), so memory stays bounded.
  constexpr std::int64_t kChunk = 256;
  std::vector<torch::Tensor> out;
  for (std::int64_t s = 0; s < obs.size(0); s += kChunk) {
    const auto n = std::min(kChunk, obs.size(0) - s);
    std::vector<torch::Generator> g(gens.begin() + s, gens.begin() + s + n);
    const auto prev = prev_actions.defined() ? nn::to_device(prev_actions.narrow(0, s, n))
                                             : torch::zeros({n, model_->act_dim()}, nn::options());
    out.push_back(plan(nn::to_device(obs.narrow(0, s, n)), prev, torch::Tensor(), g).select(1, 0));
  }
  return torch::cat(out, 0);
}

}  // namespace boms::rl
