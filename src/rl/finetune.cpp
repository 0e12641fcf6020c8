#include "rl/finetune.hpp"

#include <algorithm>
#include <sstream>

#include "core/error.hpp"
#include "nn/device_tensor.hpp"
#include "rl/bc.hpp"
#include "rl/replay_buffer.hpp"

namespace boms::rl {

std::vector<std::string> finetune_base_names() { return {"bc", "bc-sac"}; }

void check_finetune_config(const FinetuneConfig& c, const std::string& w) {
  const auto names = finetune_base_names();
  require_config(std::find(names.begin(), names.end(), c.base) != names.end(), w + "base",
                 "one of bc, bc-sac", "'" + c.base + "'");
  require_config(c.bc_epochs >= 0, w + "bc_epochs", ">= 0", std::to_string(c.bc_epochs));
  require_config(c.bc_lr > 0, w + "bc_lr", "> 0", std::to_string(c.bc_lr));
  require_config(c.bc_batch > 0, w + "bc_batch", "> 0", std::to_string(c.bc_batch));
  require_config(c.base_updates >= 0, w + "base_updates", ">= 0", std::to_string(c.base_updates));
  require_config(c.updates >= 0, w + "updates", ">= 0 (0: the base policy itself)",
                 std::to_string(c.updates));
  require_config(c.bc_weight >= 0, w + "bc_weight", ">= 0", std::to_string(c.bc_weight));
  require_config(c.tune.real_ratio >= 0 && c.tune.real_ratio <= 1, w + "real_ratio", "in [0, 1]",
                 std::to_string(c.tune.real_ratio));
  require_config(c.tune.rollout_freq > 0, w + "rollout_freq", "> 0", std::to_string(c.tune.rollout_freq));
  require_config(c.tune.rollout_batch > 0, w + "rollout_batch", "> 0", std::to_string(c.tune.rollout_batch));
  require_config(c.tune.sac.init_alpha > 0, w + "init_alpha", "> 0", std::to_string(c.tune.sac.init_alpha));
}

std::string finetune_base_settings(const FinetuneConfig& c) {
  const SacConfig& s = c.tune.sac;
  std::ostringstream o;
  o << "base " << c.base << " bc " << c.bc_epochs << ' ' << c.bc_lr << ' ' << c.bc_batch << " u "
    << c.base_updates << " sac " << s.gamma << ' ' << s.tau << ' ' << s.actor_lr << ' ' << s.critic_lr << ' '
    << s.alpha_lr << ' ' << s.init_alpha << ' ' << s.auto_alpha << ' ' << s.batch_size << ' ' << s.n_critics
    << ' ' << s.eta << " ln " << s.critic_layer_norm;
  for (int h : s.hidden) o << " h" << h;
  return o.str();
}

std::string finetune_settings(const FinetuneConfig& c) {
  const MopoConfig& m = c.tune;
  std::ostringstream o;
  o << "finetune " << finetune_base_settings(c) << " U " << c.updates << " h " << m.rollout_length
    << " lambda " << m.penalty_coef << " pk " << m.penalty_kind << " rr " << m.real_ratio << " rf "
    << m.rollout_freq << " rb " << m.rollout_batch << " retain " << m.model_retain_epochs;
  if (c.bc_weight > 0) o << " bc_weight " << c.bc_weight;  // non-default only: earlier keys stay
  return o.str();
}

namespace {

// SAC settings of the base and the fine-tune: a constant actor rate (a cosine
// schedule would restart with each fine-tune).
SacConfig constant_rate(SacConfig s) {
  s.cosine_steps = 0;
  return s;
}

}  // namespace

Sac train_finetune_base(const data::Dataset& d, const FinetuneConfig& cfg, std::uint64_t seed,
                        FinetuneBaseReport* report) {
  check_finetune_config(cfg);
  require(d.size() > 0, "finetune base", "a dataset with at least one transition", "none");
  Sac sac(d.obs_dim, d.act_dim, constant_rate(cfg.tune.sac), seed);
  FinetuneBaseReport rep;
  rep.rows = d.size();
  rep.bc_loss =
      behavior_clone(sac.actor(), d, cfg.bc_epochs, cfg.bc_batch, cfg.bc_lr, seed ^ 0x9e3779b97f4a7c15ULL);
  ReplayBuffer real(d.size(), d.obs_dim, d.act_dim);
  real.add_batch(dataset_batch(d));
  const int b = cfg.tune.sac.batch_size;
  if (cfg.base == "bc-sac") {
    for (std::int64_t u = 0; u < cfg.base_updates; ++u) {
      const SacStats st = sac.update(real.sample(b, sac.generator()));
      rep.critic_loss = st.critic_loss;
      rep.q_mean = st.q_mean;
    }
  } else {
    // Soft policy evaluation of the cloned actor: critics only, temperature fixed.
    torch::optim::Adam opt(sac.critic()->parameters(), torch::optim::AdamOptions(cfg.tune.sac.critic_lr));
    for (std::int64_t u = 0; u < cfg.base_updates; ++u) {
      const Batch batch = real.sample(b, sac.generator());
      auto target = sac.critic_target(batch);
      auto q = sac.critic()->forward(batch.obs, batch.act);
      auto loss = (q - target.unsqueeze(0)).pow(2).mean(torch::IntArrayRef{1, 2}).sum();
      opt.zero_grad();
      loss.backward();
      opt.step();
      nn::soft_update(*sac.critic_target_net(), *sac.critic(), cfg.tune.sac.tau);
      rep.critic_loss = loss.item<double>();
      if (u + 1 == cfg.base_updates) {
        torch::NoGradGuard ng;
        rep.q_mean = q.mean().item<double>();
      }
    }
  }
  rep.alpha = sac.alpha();
  if (report) *report = rep;
  return sac;
}

Sac finetune_from_base(const envs::TaskSpec& task, const data::Dataset& d,
                       dynamics::ProbabilisticEnsemble model, const FinetuneConfig& cfg,
                       const std::string& base_dir, std::uint64_t seed, MopoStats* stats) {
  check_finetune_config(cfg);
  check_mopo_inputs(d, cfg.tune);
  Sac sac(d.obs_dim, d.act_dim, constant_rate(cfg.tune.sac), seed);
  sac.load_checkpoint(base_dir);
  sac.generator().set_state(nn::make_generator(seed).get_state());  // the candidate's streams, not the base's
  MopoStats st;
  if (cfg.updates > 0) {
    nn::to_device(*model);
    model->eval();
    ReplayBuffer real(d.size(), d.obs_dim, d.act_dim);
    real.add_batch(dataset_batch(d));
    ReplayBuffer fake(model_buffer_capacity(cfg.tune), d.obs_dim, d.act_dim);
    auto& actor = sac.actor();
    auto act_of = [&](const torch::Tensor& obs) { return actor->sample(obs, sac.generator()).action; };
    if (cfg.bc_weight > 0)
      sac.set_actor_regularizer([&](const torch::Tensor& q_scale) {
        const Batch b = real.sample(cfg.tune.sac.batch_size, sac.generator());
        return cfg.bc_weight * q_scale * -actor->log_prob(b.obs, b.act.clamp(-1 + 1e-4, 1 - 1e-4)).mean();
      });
    for (std::int64_t u = 0; u < cfg.updates; ++u) {
      if (u % cfg.tune.rollout_freq == 0)
        mopo_rollout(task, model, cfg.tune, real, fake, act_of, sac.generator(), st);
      const SacStats ss = sac.update(mopo_batch(cfg.tune, real, fake, sac.generator()));
      st.q_mean = ss.q_mean;
      st.q_std = ss.q_std;
      st.alpha = ss.alpha;
    }
    sac.set_actor_regularizer({});  // it refers to this block's buffer
  }
  st.updates = cfg.updates;
  if (stats) *stats = st;
  return sac;
}

}  // namespace boms::rl
