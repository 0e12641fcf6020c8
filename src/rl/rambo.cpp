#include "rl/rambo.hpp"

#include <cmath>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "envs/task.hpp"
#include "nn/device_tensor.hpp"
#include "rl/bc.hpp"
#include "rl/replay_buffer.hpp"

namespace boms::rl {

double rambo_adv_weight(const envs::TaskSpec& task, const std::string& kind) {
  const auto* d = task.defaults(kind);
  return d ? d->rambo_adv_weight : 0.0;
}

RamboConfig rambo_defaults(const envs::TaskSpec& task, const std::string& kind) {
  RamboConfig c;
  c.policy.real_ratio = 0.5;
  c.policy.rollout_freq = 250;
  const auto* d = task.defaults(kind);
  c.policy.rollout_length = d ? d->rambo_h : 5;
  c.policy.penalty_coef = 0.0;
  c.policy.epochs = 2000;
  c.adv_weight = rambo_adv_weight(task, kind);
  return c;
}

Rambo::Rambo(const envs::TaskSpec& task, const data::Dataset& d, dynamics::ProbabilisticEnsemble model,
             RamboConfig cfg, std::uint64_t seed)
    : task_(&task),
      cfg_([&] {
        cfg.policy.penalty_coef = 0.0;  // RAMBO's pessimism comes from the adversarial model
        return cfg;
      }()),
      data_(d),
      model_(model),
      mopo_(task, d, model, cfg_.policy, seed),
      gen_(nn::make_generator(core::stream_seed(seed, core::streams::rambo_adversary))) {
  require(cfg_.adv_weight >= 0, "RAMBO adv_weight", ">= 0 (set it, or use rambo_defaults)",
          std::to_string(cfg_.adv_weight));
  model_opt_ =
      std::make_unique<torch::optim::Adam>(model_->parameters(), torch::optim::AdamOptions(cfg_.adv_lr));
}

double Rambo::pretrain_bc() {
  // The minibatch order is seeded from the adversary's generator (the order itself
  // changed when this code moved to rl/bc.cpp).
  const auto seed =
      static_cast<std::uint64_t>(torch::randint(0, 1LL << 62, {1}, gen_, torch::kLong).item<std::int64_t>());
  return behavior_clone(sac().actor(), data_, cfg_.bc_epochs, cfg_.bc_batch, cfg_.bc_lr, seed);
}

RamboAdvStats Rambo::adversarial_phase() {
  RamboAdvStats st;
  if (cfg_.adv_steps == 0) return st;
  auto& m = *model_;
  auto& actor = sac().actor();
  auto& critic = sac().critic();
  const int od = m.obs_dim, E = static_cast<int>(m.elite_index.size(0));
  const double gamma = cfg_.policy.sac.gamma;
  const auto n = data_.size();
  auto rows_of = [&](const std::vector<float>& v, int width) {
    return nn::to_device(torch::from_blob(const_cast<float*>(v.data()), {n, width}, torch::kFloat));
  };
  auto all_obs = rows_of(data_.observations, od), all_act = rows_of(data_.actions, data_.act_dim);
  auto all_next = rows_of(data_.next_observations, od), all_rew = rows_of(data_.rewards, 1);
  const double log2pi = std::log(2 * M_PI);

  // Weighted log-likelihood of (obs, act) -> sample under the elites (log of the mean likelihood).
  auto weighted_logp = [&](const torch::Tensor& obs, const torch::Tensor& act, const torch::Tensor& sample,
                           const torch::Tensor& adv) {
    auto [mean, logvar] = m.predict_members(obs, act);  // [K, B, out]
    auto me = mean.index_select(0, m.elite_index), lve = logvar.index_select(0, m.elite_index);
    auto lp = -0.5 * (((sample.unsqueeze(0) - me).pow(2) * (-lve).exp()) + lve + log2pi).sum(2);  // [E, B]
    auto logp = torch::logsumexp(lp, 0) - std::log(static_cast<double>(E));                       // [B]
    return (logp * adv).mean();
  };

  torch::Tensor first_obs, first_act, first_sample, first_adv;
  for (int step = 0; step < cfg_.adv_steps; ++step) {
    torch::Tensor obs, act, sample, adv;
    {
      torch::NoGradGuard ng;
      auto idx = nn::randint(n, {cfg_.adv_batch}, gen_, all_obs.device());
      obs = all_obs.index_select(0, idx);
      act = actor->sample(obs, gen_).action;
      auto [mean, logvar] = m.predict_members(obs, act);
      const auto b = obs.size(0);
      auto pick = m.elite_index.index_select(0, nn::randint(E, {b}, gen_, mean.device()));
      auto rows = torch::arange(b, torch::TensorOptions(torch::kLong).device(mean.device()));
      auto mu = mean.index({pick, rows}), sd = (0.5 * logvar.index({pick, rows})).exp();
      sample = mu + sd * nn::randn(mu.sizes(), gen_, mu.device());
      auto next = obs + sample.narrow(1, 0, od);
      auto rew = sample.narrow(1, od, 1);
      auto done = nn::to_device(terminal_flags(*task_, next));
      auto next_act = actor->sample(next, gen_).action;
      auto q_next = std::get<0>(critic->forward(next, next_act).min(0));  // [B, 1]
      auto q = std::get<0>(critic->forward(obs, act).min(0));
      adv = (rew + gamma * (1 - done) * q_next - q).squeeze(1);
      adv = (adv - adv.mean()) / (adv.std() + 1e-6);
    }
    if (step == 0) {
      first_obs = obs, first_act = act, first_sample = sample, first_adv = adv;
      torch::NoGradGuard ng;
      st.weighted_logp = weighted_logp(obs, act, sample, adv).item<double>();
    }
    auto adv_loss = cfg_.adv_weight * weighted_logp(obs, act, sample, adv);
    // Supervised Gaussian NLL on a real batch (all members), as in model training.
    auto ridx = nn::randint(n, {cfg_.adv_batch}, gen_, all_obs.device());
    auto ro = all_obs.index_select(0, ridx), ra = all_act.index_select(0, ridx);
    auto target = torch::cat({all_next.index_select(0, ridx) - ro, all_rew.index_select(0, ridx)}, 1);
    auto [mean, logvar] = m.predict_members(ro, ra);
    auto sl = (((mean - target.unsqueeze(0)).pow(2) * (-logvar).exp()).mean(torch::IntArrayRef{1, 2}) +
               logvar.mean(torch::IntArrayRef{1, 2}))
                  .sum() +
              cfg_.logvar_coef * (m.max_logvar.sum() - m.min_logvar.sum()) + m.decay_loss();
    auto loss = adv_loss + sl;
    model_opt_->zero_grad();
    loss.backward();
    model_opt_->step();
    st.adv_loss = adv_loss.item<double>();
    st.sl_loss = sl.item<double>();
  }
  {
    torch::NoGradGuard ng;
    st.weighted_logp_end = weighted_logp(first_obs, first_act, first_sample, first_adv).item<double>();
  }
  last_ = st;
  return st;
}

void Rambo::train(const std::function<void(int, const MopoStats&, const RamboAdvStats&)>& on_epoch) {
  if (cfg_.bc_epochs > 0) pretrain_bc();
  mopo_.train(
      [&](int epoch, const MopoStats& s) {
        if (on_epoch) on_epoch(epoch, s, last_);
      },
      [&](std::int64_t step) {
        if (step > 0 && step % cfg_.adv_every == 0) adversarial_phase();
      });
}

}  // namespace boms::rl
