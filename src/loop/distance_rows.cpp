#include "loop/distance_rows.hpp"

#include "core/rng.hpp"

namespace boms::loop {

DistanceRows::DistanceRows(const dynamics::CandidateSet& set, const data::Dataset& q, int n_states, double alpha,
                           std::uint64_t seed)
    : seed_(seed) {
  for (int i = 0; i < set.size(); ++i) models_.push_back(dynamics::load_model(set, i));
  stacked_ = std::make_unique<distance::StackedModels>(models_);
  auto gen = nn::make_generator(core::Rng(seed).derive("distance-states").seed());
  auto idx = torch::randint(q.size(), {n_states}, gen, torch::kLong);
  auto all = torch::from_blob(const_cast<float*>(q.observations.data()), {q.size(), q.obs_dim}, torch::kFloat);
  states_ = all.index_select(0, idx).clone();
  cfg_.alpha = alpha;
}

Eigen::VectorXd DistanceRows::row(int c, const nn::TanhGaussianActor& policy, std::uint64_t stream) const {
  const std::uint64_t dseed = core::Rng(seed_).derive("distance", stream).seed();
  return distance::distance_row(*stacked_, c, states_, distance::actor_actions(policy, dseed), cfg_, dseed);
}

Eigen::VectorXd DistanceRows::row(int c, const nn::TanhGaussianActor& policy, std::uint64_t seed,
                                  distance::DistanceKind kind) const {
  distance::DistanceConfig k = cfg_;
  k.kind = kind;
  return distance::distance_row(*stacked_, c, states_, distance::actor_actions(policy, seed), k, seed);
}

}  // namespace boms::loop
