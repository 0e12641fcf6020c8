// P independent SAC learners trained in lockstep as stacked networks: every
// layer of the P actors is one [P, in, out] batched matmul, every layer of the
// P x N critics one [P*N, in, out] matmul, so one update() is one pass of a
// few large ops instead of P passes of many small ones (op overhead dominates
// SAC at widths 64-256 on a CPU).
//
// Policy p is exactly the Sac(obs_dim, act_dim, cfg, seeds[p]) it would be on
// its own: it starts from that learner's weights, draws its noise from its own
// generator in the same order, and its loss terms touch only its own
// parameters (Adam is elementwise, so one optimizer over the stacked tensors
// equals P optimizers). Tested: P stacked updates equal P single trainings to
// float tolerance (tests/test_sac.cpp, StackedSac.*).
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "nn/layers.hpp"
#include "rl/replay_buffer.hpp"
#include "rl/sac.hpp"

namespace boms::rl {

// A batch per policy, stacked: obs [P, B, od], act [P, B, ad], rew/done [P, B, 1], next_obs [P, B, od].
Batch stack_batches(const std::vector<Batch>& batches);

class StackedSac {
 public:
  // One learner per seed, with the same config.
  StackedSac(int obs_dim, int act_dim, SacConfig cfg, const std::vector<std::uint64_t>& seeds);
  int size() const { return p_; }
  // One update of every learner on its own batch (stack_batches layout). Returns per-learner stats.
  std::vector<SacStats> update(const Batch& stacked);
  // Learner p's generator (replay sampling draws from it, as Sac::generator()).
  torch::Generator& generator(int p) { return gens_[p]; }
  // Learner p's actor as a standalone TanhGaussianActor (a copy): to evaluate, roll out or save.
  nn::TanhGaussianActor actor(int p) const;
  // Learner p's stochastic action for obs [B, od], drawn from its generator (no grad).
  torch::Tensor sample_action(int p, const torch::Tensor& obs);
  void save_actor(int p, const std::string& path, const std::map<std::string, std::string>& meta = {}) const;
  std::int64_t updates() const { return updates_; }
  const SacConfig& config() const { return cfg_; }
  std::vector<double> alphas() const;
  // Everything an update depends on (networks, optimizer moments, temperatures,
  // each learner's generator, the update count), so a resumed run continues
  // exactly as an uninterrupted one.
  void save_checkpoint(const std::string& dir) const;
  void load_checkpoint(const std::string& dir);
  // Learner p's first critic layer weights, [N, in, out] (for tests).
  torch::Tensor critic_member_weights(int p) const {
    return critic_->layers[0]->weight.narrow(0, p * n_, n_).detach();
  }

 private:
  struct ActorOut {
    torch::Tensor action, log_prob;  // [P, B, ad], [P, B, 1]
  };
  ActorOut sample(const torch::Tensor& obs);     // obs [P, B, od], noise per learner
  torch::Tensor diversity_loss(const Batch& b);  // EDAC's term per learner, [P]
  torch::Tensor min_q(nn::EnsembleMlp& q, const torch::Tensor& obs,
                      const torch::Tensor& act);  // -> [P, B, 1]
  int p_, n_, od_, ad_;
  SacConfig cfg_;
  std::vector<torch::Generator> gens_;
  nn::EnsembleMlp actor_{nullptr}, critic_{nullptr}, critic_target_{nullptr};
  torch::Tensor log_alpha_;  // [P, 1, 1]
  std::vector<torch::Tensor> actor_params_;
  std::unique_ptr<torch::optim::Adam> actor_opt_, critic_opt_, alpha_opt_;
  std::int64_t updates_ = 0;
};

}  // namespace boms::rl
