// The settings of the policy learners and of FQE, without LibTorch: profiles,
// the CLI and cache keys read them; sac.hpp, mopo.hpp, rambo.hpp and fqe.hpp
// hold the learners themselves.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/config.hpp"
#include "envs/task.hpp"

namespace boms::rl {

// [policy] seeds: how the candidates' policies are seeded.
// - shared: every candidate's policy gets the same seed, so the same initial
//   weights, minibatch draws, action noise and rollout starts (common random
//   numbers, as the BOMS authors' code re-seeds with one seed per candidate);
//   policies then differ only through their models.
// - per_candidate: a seed derived from each candidate's content hash (boms
//   before 0.3).
enum class PolicySeeds { shared, per_candidate };

struct SacConfig {
  std::vector<int> hidden{256, 256};  // actor and each critic
  double gamma = 0.99;
  double tau = 0.005;  // soft target update every step
  double actor_lr = 1e-4;
  double critic_lr = 3e-4;
  double alpha_lr = 1e-4;
  double init_alpha = 1.0;
  bool auto_alpha = true;
  double target_entropy = 0;      // 0: -act_dim
  std::int64_t cosine_steps = 0;  // > 0: actor lr cosine-annealed to 0 over this many updates
  int batch_size = 256;
  // Critic ensemble: n_critics Q networks, the Bellman target and the actor use
  // the min over all of them (2: SAC's twin critics; 10: RAVL / EDAC).
  int n_critics = 2;
  // EDAC's diversity term: eta * mean over pairs of the cosine similarity of
  // the members' action gradients dQ_k/da, added to the critic loss (0: off).
  double eta = 0;
  // LayerNorm (without learned scale and shift) after each hidden layer of
  // every critic: bounds Q extrapolation, the usual guard when a critic is
  // fine-tuned on data it was not trained on (Ball et al. 2023, RLPD).
  bool critic_layer_norm = false;
};

// Reads the keys of a [sac] table over the defaults in `base`.
SacConfig sac_config_from_toml(const core::Config& t, SacConfig base = {});

struct MopoConfig {
  SacConfig sac;
  int epochs = 3000;
  int steps_per_epoch = 1000;
  int rollout_freq = 1000;
  int rollout_batch = 50000;
  int rollout_length = 5;                  // h
  double penalty_coef = 1.0;               // lambda
  std::string penalty_kind = "aleatoric";  // see ProbabilisticEnsembleImpl::penalty_of
  double real_ratio = 0.05;
  int model_retain_epochs = 5;  // model buffer keeps this many rollout batches
};
MopoConfig mopo_config_from_toml(const core::Config& t, MopoConfig base = {});
// OfflineRL-Kit's (h, lambda) for D4RL v2 task/kind; InputError for unknown pairs.
std::pair<int, double> mopo_defaults(const envs::TaskSpec& task, const std::string& kind);

// [policy] method = "finetune": one base policy per candidate set, then per
// candidate U updates of penalized SAC (MOPO's objective) on that candidate's
// model, starting from the base's actor, critics and temperature
// (rl/finetune.hpp). The base is trained once on the real data:
// - "bc": the actor by behavior cloning, then base_updates of soft policy
//   evaluation of that actor (critics only, temperature fixed at init_alpha);
// - "bc-sac": the actor by behavior cloning, then base_updates of SAC on the
//   real data (actor, critics and temperature).
struct FinetuneConfig {
  MopoConfig tune;          // the fine-tune's SAC, rollouts, h, lambda, real ratio (epochs unused)
  std::string base = "bc";  // "bc" | "bc-sac"
  int bc_epochs = 10;       // behavior cloning: passes over the data
  double bc_lr = 1e-3;
  int bc_batch = 256;
  std::int64_t base_updates = 20000;  // critic (and, for bc-sac, actor) updates on the real data
  std::int64_t updates = 5000;        // U: fine-tune updates per candidate (0: the base itself)
  // Pull toward the data in the fine-tune's actor loss: bc_weight x mean|Q| x
  // the mean -log pi(a | s) of a real minibatch (TD3+BC's normalization; 0.4
  // is its alpha = 2.5). 0: plain penalized SAC.
  double bc_weight = 0.0;
};
// Reads a [finetune] table over `base` (whose tune holds the profile's MOPO
// settings): base, bc_epochs, bc_lr, bc_batch, base_updates, updates, bc_weight,
// rollout_length, penalty_coef, real_ratio, rollout_freq, rollout_batch,
// model_retain_epochs, init_alpha, critic_layer_norm.
FinetuneConfig finetune_config_from_toml(const core::Config& t, FinetuneConfig base = {});
std::vector<std::string> finetune_base_names();  // "bc", "bc-sac"
// A stable text of every setting of the base (its cache file's key) and of the whole method.
std::string finetune_base_settings(const FinetuneConfig& c);
std::string finetune_settings(const FinetuneConfig& c);

struct RamboConfig {
  MopoConfig policy;   // SAC and rollouts (penalty_coef ignored: 0)
  int bc_epochs = 50;  // behavior-cloning pretraining of the actor
  double bc_lr = 1e-4;
  int bc_batch = 256;
  int adv_every = 1000;  // policy updates between adversarial model phases
  int adv_steps = 1000;  // model gradient steps per phase
  int adv_batch = 256;
  double adv_lr = 3e-4;
  double adv_weight = -1;      // < 0: the task/kind default (rambo_adv_weight)
  double logvar_coef = 0.001;  // weight of the learned log-variance bounds in the supervised loss
};
RamboConfig rambo_config_from_toml(const core::Config& t, RamboConfig base = {});
// RAMBO's policy defaults (real_ratio 0.5, rollouts every 250 updates, h = 5; 2 on walker2d-medium-expert).
RamboConfig rambo_defaults(const envs::TaskSpec& task, const std::string& kind);
// The spec's adversarial weight: 3e-4 for halfcheetah medium/medium-replay,
// hopper medium/medium-replay, walker2d medium-expert; 0 elsewhere.
double rambo_adv_weight(const envs::TaskSpec& task, const std::string& kind);

// Online SAC in the true environment (behavior policies).
struct OnlineSacConfig {
  SacConfig sac;
  std::int64_t total_steps = 1000000;
  std::int64_t start_steps = 10000;  // uniform random actions before this many steps
  std::int64_t update_after = 1000;  // no updates before this many steps
  std::int64_t buffer_size = 1000000;
  std::int64_t eval_every = 10000;
  int eval_episodes = 5;
  std::int64_t checkpoint_every = 50000;
};
OnlineSacConfig online_sac_config_from_toml(const core::Config& t, OnlineSacConfig base = {});

// What one adversarial model phase did (RAMBO).
struct RamboAdvStats {
  double adv_loss = 0;           // adv_weight * mean(log p * normalized advantage), last step
  double sl_loss = 0;            // supervised NLL on real data, last step
  double weighted_logp = 0;      // mean(log p * normalized advantage), first step of the phase
  double weighted_logp_end = 0;  // the same after the phase (on the same batch)
};

struct FqeConfig {
  std::vector<int> hidden{256, 256};
  double lr = 3e-4;
  double weight_decay = 1e-5;  // AdamW
  int batch_size = 256;
  double gamma = 0.99;
  double tau = 0.005;
  std::int64_t updates = 250000;  // the reference code runs up to 1e6
};
FqeConfig fqe_config_from_toml(const core::Config& t, FqeConfig base = {});

// [planner]: MPPI in the candidate's model (rl/planner.hpp). Defaults: MOPP's
// hopper-medium settings (Zhan et al. 2022, zhanzxy5/MOPP run_planning.sh);
// MBOP's are H 10, N 1000, kappa 0.9, sigma 0.08, beta 0.6.
struct PlannerConfig {
  int horizon = 4;       // H
  int population = 100;  // N (rounded up to a multiple of the model's elites)
  double sigma = 0.25;   // std of the Gaussian noise on the prior's pre-tanh output
  double kappa = 0.3;    // MPPI weights softmax(kappa * score)
  double beta = 0.0;     // mixing with the previous plan
  double penalty = 1.0;  // lambda on the member's ||std|| at each step
  // The data-trained parts (once per candidate set): BC prior b(s, a_prev) and value V(s).
  std::vector<int> hidden{256, 256};
  int prior_updates = 20000;
  int prior_batch = 256;
  double prior_lr = 1e-3;
  // The prior's behavior cloning uses the rows of the best prior_top share of
  // the data's episodes by return (filtered BC, "%BC"); 1: every row. The
  // value is fit on every row either way.
  double prior_top = 1.0;
  int value_horizon = 100;  // V(s) fits sum_{k < value_horizon} gamma^k r_{t+k} of the data
  double value_gamma = 0.99;
  // FQE of a planner plans once on this many sampled dataset rows (their next
  // states and the initial states) and fits on those rows only.
  int fqe_rows = 5000;
};
PlannerConfig planner_config_from_toml(const core::Config& t, PlannerConfig base = {});
// A stable text of every planner setting (hashed into cache keys).
std::string planner_settings(const PlannerConfig& c);

}  // namespace boms::rl
