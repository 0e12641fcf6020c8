#include "rl/mopo.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "envs/task.hpp"
#include "nn/device_tensor.hpp"

namespace boms::rl {

std::pair<int, double> mopo_defaults(const envs::TaskSpec& task, const std::string& kind) {
  if (const auto* d = task.defaults(kind)) return {d->mopo_h, d->mopo_lambda};
  std::string kinds;
  for (const auto& k : task.kinds()) kinds += (kinds.empty() ? "" : ", ") + k;
  throw InputError("MOPO defaults",
                   "a dataset kind with (h, lambda) in the task's registry entry (" + task.name + ": " +
                       (kinds.empty() ? "none, a task without datasets" : kinds) + ")",
                   "'" + task.name + "-" + kind + "'");
}

torch::Tensor terminal_flags(const envs::TaskSpec& task, const torch::Tensor& next_obs) {
  const auto& id = task;
  auto next = nn::host(next_obs).contiguous();  // the terminal rule reads the host copy
  const auto b = next.size(0);
  auto done = torch::zeros({b, 1});
  float* dp = done.data_ptr<float>();
  const float* p = next.data_ptr<float>();
  std::vector<double> row(next.size(1));
  for (std::int64_t i = 0; i < b; ++i) {
    for (std::size_t k = 0; k < row.size(); ++k) row[k] = p[i * row.size() + k];
    if (envs::is_terminal_obs(id, row.data(), static_cast<int>(row.size()))) dp[i] = 1.0f;
  }
  return done;
}

Sac offline_sac(const data::Dataset& d, SacConfig cfg, std::int64_t updates, std::uint64_t seed) {
  require(d.size() > 0, "offline SAC dataset", "at least one transition", "none");
  if (cfg.cosine_steps == 0) cfg.cosine_steps = updates;
  Sac sac(d.obs_dim, d.act_dim, cfg, seed);
  ReplayBuffer real(d.size(), d.obs_dim, d.act_dim);
  real.add_batch(dataset_batch(d));
  for (std::int64_t u = 0; u < updates; ++u) sac.update(real.sample(cfg.batch_size, sac.generator()));
  return sac;
}

Mopo::Mopo(const envs::TaskSpec& task, const data::Dataset& d, dynamics::ProbabilisticEnsemble model,
           MopoConfig cfg, std::uint64_t seed)
    : task_(&task),
      cfg_(cfg),
      model_(std::move(model)),
      sac_(
          d.obs_dim, d.act_dim,
          [&] {
            SacConfig s = cfg.sac;
            if (s.cosine_steps == 0)
              s.cosine_steps = static_cast<std::int64_t>(cfg.epochs) * cfg.steps_per_epoch;
            return s;
          }(),
          seed),
      real_(std::max<std::int64_t>(d.size(), 1), d.obs_dim, d.act_dim),
      fake_(model_buffer_capacity(cfg), d.obs_dim, d.act_dim) {
  check_mopo_inputs(d, cfg);
  real_.add_batch(dataset_batch(d));
  nn::to_device(*model_);
  model_->eval();
}

void mopo_rollout(const envs::TaskSpec& task, dynamics::ProbabilisticEnsemble& model, const MopoConfig& cfg,
                  const ReplayBuffer& real, ReplayBuffer& fake,
                  const std::function<torch::Tensor(const torch::Tensor&)>& act_of, torch::Generator& gen,
                  MopoStats& stats) {
  torch::NoGradGuard ng;
  auto obs = real.sample(cfg.rollout_batch, gen).obs;
  double pen_sum = 0, rew_sum = 0;
  std::int64_t rows = 0, alive_rows = 0;
  for (int h = 0; h < cfg.rollout_length && obs.size(0) > 0; ++h) {
    auto act = act_of(obs);
    auto st = model->step(obs, act, gen, cfg.penalty_kind == "aleatoric");
    if (cfg.penalty_kind != "aleatoric") {
      auto [mean, logvar] = model->predict_members(obs, act);
      st.penalty = dynamics::ProbabilisticEnsembleImpl::penalty_of(cfg.penalty_kind, mean,
                                                                   (0.5 * logvar).exp(), model->obs_dim);
    }
    auto next = st.next_obs.contiguous();
    const auto b = next.size(0);
    const auto done_host = terminal_flags(task, next);
    auto done = nn::to_device(done_host);
    auto r = st.reward - cfg.penalty_coef * st.penalty;
    fake.add_batch({obs, act, r, next, done});
    pen_sum += st.penalty.sum().item<double>();
    rew_sum += st.reward.sum().item<double>();
    rows += b;
    auto alive = (done_host.squeeze(1) < 0.5).nonzero().squeeze(1);
    alive_rows += alive.size(0);
    obs = next.index_select(0, nn::to_device(alive));
  }
  stats.mean_penalty = rows ? pen_sum / rows : 0;
  stats.mean_model_reward = rows ? rew_sum / rows : 0;
  stats.rollout_survival = rows ? double(alive_rows) / rows : 0;
}

Batch mopo_batch(const MopoConfig& cfg, const ReplayBuffer& real, const ReplayBuffer& fake,
                 torch::Generator& gen) {
  const int real_b = static_cast<int>(std::lround(cfg.sac.batch_size * cfg.real_ratio));
  const int fake_b = cfg.sac.batch_size - real_b;
  if (real_b > 0 && fake_b > 0 && fake.size() > 0)
    return concat(real.sample(real_b, gen), fake.sample(fake_b, gen));
  if (fake_b > 0 && fake.size() > 0) return fake.sample(cfg.sac.batch_size, gen);
  return real.sample(cfg.sac.batch_size, gen);
}

void check_mopo_inputs(const data::Dataset& d, const MopoConfig& cfg) {
  require(d.size() > 0, "MOPO dataset", "at least one transition", "none");
  require(cfg.rollout_length > 0, "MOPO rollout_length", "> 0", std::to_string(cfg.rollout_length));
  require(cfg.penalty_coef >= 0, "MOPO penalty_coef", ">= 0", std::to_string(cfg.penalty_coef));
  require(cfg.rollout_freq > 0, "MOPO rollout_freq", "> 0", std::to_string(cfg.rollout_freq));
}

std::int64_t model_buffer_capacity(const MopoConfig& cfg) {
  return std::max<std::int64_t>(
      static_cast<std::int64_t>(cfg.rollout_batch) * cfg.rollout_length * cfg.model_retain_epochs, 1);
}

void Mopo::train(const std::function<void(int, const MopoStats&)>& on_epoch,
                 const std::function<void(std::int64_t)>& before_update) {
  auto& actor = sac_.actor();
  auto act_of = [&](const torch::Tensor& obs) { return actor->sample(obs, sac_.generator()).action; };
  std::int64_t step = 0;
  for (int epoch = 1; epoch <= cfg_.epochs; ++epoch) {
    for (int s = 0; s < cfg_.steps_per_epoch; ++s, ++step) {
      if (before_update) before_update(step);
      if (step % cfg_.rollout_freq == 0)
        mopo_rollout(*task_, model_, cfg_, real_, fake_, act_of, sac_.generator(), stats_);
      const SacStats ss = sac_.update(mopo_batch(cfg_, real_, fake_, sac_.generator()));
      stats_.q_mean = ss.q_mean;
      stats_.alpha = ss.alpha;
      stats_.q_std = ss.q_std;
    }
    stats_.updates = sac_.updates();
    if (on_epoch) on_epoch(epoch, stats_);
  }
}

}  // namespace boms::rl
