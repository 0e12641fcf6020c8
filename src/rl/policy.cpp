#include "rl/policy.hpp"

#include "core/error.hpp"
#include "nn/device_tensor.hpp"

namespace boms::rl {

torch::Tensor to_tensor(const envs::RowMatrix& m) {
  // One batched transfer per vectorized step: the simulation's rows onto the device.
  return nn::to_device(torch::from_blob(const_cast<double*>(m.data()), {m.rows(), m.cols()}, torch::kDouble)
                           .to(torch::kFloat));
}

void from_tensor(const torch::Tensor& t, envs::RowMatrix& m) {
  auto d = nn::host(t).to(torch::kDouble).contiguous();
  m.resize(d.size(0), d.size(1));
  std::copy(d.data_ptr<double>(), d.data_ptr<double>() + d.numel(), m.data());
}

envs::BatchPolicy actor_policy(nn::TanhGaussianActor actor, bool det, std::shared_ptr<torch::Generator> gen) {
  if (!det && !gen) gen = std::make_shared<torch::Generator>(nn::make_generator(0));
  nn::to_device(*actor);
  return [actor, det, gen](const envs::RowMatrix& obs, envs::RowMatrix& act) mutable {
    torch::NoGradGuard ng;
    auto o = to_tensor(obs);
    auto a = det ? actor->deterministic(o) : actor->sample(o, *gen).action;
    from_tensor(a, act);
  };
}

ActorPolicy::ActorPolicy(nn::TanhGaussianActor actor) : actor_(std::move(actor)) { nn::to_device(*actor_); }

void ActorPolicy::reset(int, std::uint64_t seed) {
  gen_ = std::make_shared<torch::Generator>(nn::make_generator(seed));
}

torch::Tensor ActorPolicy::act(const torch::Tensor& obs, bool deterministic) {
  torch::NoGradGuard ng;
  const auto o = nn::to_device(obs);
  if (deterministic) return actor_->deterministic(o);
  require(gen_ != nullptr, "actor policy", "reset(batch, seed) before stochastic actions", "no reset");
  return actor_->sample(o, *gen_).action;
}

torch::Tensor ActorPolicy::act_states(const torch::Tensor& obs, const torch::Tensor&, bool deterministic,
                                      std::uint64_t seed) {
  torch::NoGradGuard ng;
  const auto o = nn::to_device(obs);
  if (deterministic) return actor_->deterministic(o);
  auto gen = nn::make_generator(seed);
  return actor_->sample(o, gen).action;
}

PolicyPtr make_actor_policy(nn::TanhGaussianActor actor) {
  return std::make_shared<ActorPolicy>(std::move(actor));
}

nn::TanhGaussianActor actor_of(const Policy& p, const std::string& where) {
  if (auto* a = dynamic_cast<const ActorPolicy*>(&p)) return a->actor();
  throw InputError(where, "an actor network policy", "a " + p.kind() + " policy");
}

std::function<torch::Tensor(const torch::Tensor&, const torch::Tensor&)> state_actions(PolicyPtr policy,
                                                                                       bool deterministic,
                                                                                       std::uint64_t seed) {
  return [policy, deterministic, seed](const torch::Tensor& obs, const torch::Tensor& prev) {
    return policy->act_states(obs, prev, deterministic, seed);
  };
}

envs::BatchPolicy batch_policy(PolicyPtr policy, bool deterministic, std::uint64_t seed) {
  auto started = std::make_shared<bool>(false);
  return [policy, deterministic, seed, started](const envs::RowMatrix& obs, envs::RowMatrix& act) {
    if (!*started) {
      policy->reset(static_cast<int>(obs.rows()), seed);
      *started = true;
    }
    from_tensor(policy->act(to_tensor(obs), deterministic), act);
  };
}

}  // namespace boms::rl
