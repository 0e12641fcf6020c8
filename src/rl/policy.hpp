// The policy BOMS evaluates, measures distances under and estimates by FQE:
// a network (ActorPolicy) or a planner in the candidate's model
// (rl::MppiPlanner, rl/planner.hpp). Every consumer (the evaluator, distance
// rows, FQE, the policy cache, banks) takes this interface.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "envs/vec_env.hpp"
#include "nn/layers.hpp"

namespace boms::rl {

class Policy {
 public:
  virtual ~Policy() = default;
  virtual std::string kind() const = 0;  // "actor" or "planner"
  // Starts `batch` episodes in lockstep; their stochastic actions (a
  // planner's noise) draw from a generator seeded with `seed`.
  virtual void reset(int batch, std::uint64_t seed) = 0;
  // One step of those episodes: observations [batch, od] -> actions [batch, ad] in [-1, 1];
  // deterministic: the policy's mode (an actor's tanh of the mean).
  virtual torch::Tensor act(const torch::Tensor& obs, bool deterministic) = 0;
  // Independent states (distance rows, FQE targets): no episode state is read
  // or changed, and draws come from a generator seeded with `seed` afresh for
  // each call, so the same states always get the same actions. prev_actions
  // [batch, ad]: each state's previous action in its episode (the data's),
  // which a planner's prior b(s, a_prev) reads and an actor ignores;
  // undefined where it is not known (an episode's first state: 0).
  virtual torch::Tensor act_states(const torch::Tensor& obs, const torch::Tensor& prev_actions,
                                   bool deterministic, std::uint64_t seed) = 0;
  // The same with no previous actions known.
  torch::Tensor act_states(const torch::Tensor& obs, bool deterministic, std::uint64_t seed) {
    return act_states(obs, torch::Tensor(), deterministic, seed);
  }
  // True when act_states costs far more than a network pass (a planner).
  virtual bool expensive() const { return false; }
};
using PolicyPtr = std::shared_ptr<Policy>;

// A tanh-Gaussian actor network as a Policy.
class ActorPolicy final : public Policy {
 public:
  explicit ActorPolicy(nn::TanhGaussianActor actor);  // moved onto the device (nn/device.hpp)
  std::string kind() const override { return "actor"; }
  void reset(int batch, std::uint64_t seed) override;
  torch::Tensor act(const torch::Tensor& obs, bool deterministic) override;
  using Policy::act_states;
  torch::Tensor act_states(const torch::Tensor& obs, const torch::Tensor& prev_actions, bool deterministic,
                           std::uint64_t seed) override;
  const nn::TanhGaussianActor& actor() const { return actor_; }

 private:
  nn::TanhGaussianActor actor_;
  std::shared_ptr<torch::Generator> gen_;
};

PolicyPtr make_actor_policy(nn::TanhGaussianActor actor);
// The actor of an ActorPolicy; an InputError naming `where` for a policy of another kind.
nn::TanhGaussianActor actor_of(const Policy& p, const std::string& where);

// act_states as a function of the states and their previous actions, for
// distance rows and the fixed-policy ablations (distance::ActionsOf).
std::function<torch::Tensor(const torch::Tensor&, const torch::Tensor&)> state_actions(PolicyPtr policy,
                                                                                       bool deterministic,
                                                                                       std::uint64_t seed);

// A Policy as a batch policy for envs::run_episodes: reset(rows, seed) at the
// first call, then act at every step.
envs::BatchPolicy batch_policy(PolicyPtr policy, bool deterministic, std::uint64_t seed);

// Deterministic (tanh of the mean) or stochastic actions from `actor`.
// The generator is shared so repeated calls continue one random stream.
envs::BatchPolicy actor_policy(nn::TanhGaussianActor actor, bool deterministic,
                               std::shared_ptr<torch::Generator> gen = nullptr);

// actor_file_policy (an actor file as a batch policy) is declared in rl/actor_file.hpp.

// Row-major double matrix <-> float tensor.
torch::Tensor to_tensor(const envs::RowMatrix& m);
void from_tensor(const torch::Tensor& t, envs::RowMatrix& m);

}  // namespace boms::rl
