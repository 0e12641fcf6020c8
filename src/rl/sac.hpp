// Soft Actor-Critic (Haarnoja et al. 2018) with automatic entropy temperature.
// One update() consumes one batch; where batches come from (online replay,
// MOPO's real/model mix, RAMBO) is the caller's business, so MOPO and RAMBO
// extend SAC by feeding it batches instead of copying it.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "nn/layers.hpp"
#include "rl/configs.hpp"
#include "rl/replay_buffer.hpp"

namespace boms::rl {

struct SacStats {
  double critic_loss = 0, actor_loss = 0, alpha = 0, alpha_loss = 0, q_mean = 0, entropy = 0;
  double q_std = 0;           // std over critics of Q(s, a), mean over the batch (ensemble disagreement)
  double diversity_loss = 0;  // EDAC's term before eta (0 when eta = 0)
};

class Sac {
 public:
  Sac(int obs_dim, int act_dim, SacConfig cfg, std::uint64_t seed);
  SacStats update(const Batch& b);
  // Actions for a batch of observations ([B, od] float32) as [B, ad].
  torch::Tensor act(const torch::Tensor& obs, bool deterministic);
  std::vector<double> act(const std::vector<double>& obs, bool deterministic);

  // Policy only (actor), for evaluation and datasets.
  void save_actor(const std::string& path, const std::map<std::string, std::string>& meta = {}) const;
  // Everything needed to continue training: networks, targets, temperature, optimizers, update count.
  void save_checkpoint(const std::string& dir) const;
  void load_checkpoint(const std::string& dir);

  nn::TanhGaussianActor& actor() { return actor_; }
  nn::CriticEnsemble& critic() { return critic_; }
  nn::CriticEnsemble& critic_target_net() { return critic_target_; }
  const SacConfig& config() const { return cfg_; }
  std::int64_t updates() const { return updates_; }
  double alpha() const;
  torch::Generator& generator() { return gen_; }
  int obs_dim() const { return obs_dim_; }
  int act_dim() const { return act_dim_; }

  // An extra term of the actor loss, called at every update with the batch's
  // mean |Q| of the policy's actions (detached): a fine-tune's pull toward the
  // data (rl/finetune.hpp). Empty: plain SAC.
  void set_actor_regularizer(std::function<torch::Tensor(const torch::Tensor& q_scale)> f) {
    actor_reg_ = std::move(f);
  }

  // Hooks for extensions: the critic target for a batch (no grad).
  torch::Tensor critic_target(const Batch& b);
  // EDAC's diversity term for a batch (with grad, before eta): the mean over
  // the batch of the summed pairwise cosine similarities of dQ_k/da, / (N - 1).
  torch::Tensor diversity_loss(const Batch& b);

 private:
  int obs_dim_, act_dim_;
  SacConfig cfg_;
  torch::Generator gen_;
  nn::TanhGaussianActor actor_{nullptr};
  nn::CriticEnsemble critic_{nullptr}, critic_target_{nullptr};
  torch::Tensor log_alpha_;
  std::unique_ptr<torch::optim::Adam> actor_opt_, critic_opt_, alpha_opt_;
  std::vector<torch::Tensor> actor_params_;
  std::int64_t updates_ = 0;
  std::function<torch::Tensor(const torch::Tensor&)> actor_reg_;
};

// The actor's cosine schedule: lr = base * (1 + cos(pi * min(1, updates / steps))) / 2 (nothing when steps <=
// 0). The network and optimizer files of a SAC checkpoint (actor.pt, critic.pt, critic_target.pt,
// actor_opt.pt, critic_opt.pt, alpha_opt.pt), shared by Sac and StackedSac.
void save_sac_parts(const std::string& dir, const torch::nn::Module& actor, const torch::nn::Module& critic,
                    const torch::nn::Module& critic_target, const torch::optim::Adam& actor_opt,
                    const torch::optim::Adam& critic_opt, const torch::optim::Adam& alpha_opt);
void load_sac_parts(const std::string& dir, torch::nn::Module& actor, torch::nn::Module& critic,
                    torch::nn::Module& critic_target, torch::optim::Adam& actor_opt,
                    torch::optim::Adam& critic_opt, torch::optim::Adam& alpha_opt);

void set_cosine_lr(torch::optim::Adam& opt, double base_lr, std::int64_t updates, std::int64_t cosine_steps);

// Saves an actor with the metadata load_actor_file needs (obs/act dims, hidden sizes).
void save_actor_module(const nn::TanhGaussianActor& actor, int obs_dim, int act_dim,
                       const std::vector<int>& hidden, const std::string& path,
                       const std::map<std::string, std::string>& meta = {});

// Loads an actor saved by save_actor (shape-checked); obs/act dims from the file's metadata.
nn::TanhGaussianActor load_actor(const std::string& path, int obs_dim, int act_dim,
                                 std::vector<int> hidden = {256, 256});

}  // namespace boms::rl
