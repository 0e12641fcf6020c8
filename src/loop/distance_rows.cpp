#include "loop/distance_rows.hpp"

#include "core/error.hpp"
#include "core/rng.hpp"
#include "data/d4rl_hdf5.hpp"
#include "loop/candidate_rows.hpp"
#include "loop/policy_cache.hpp"
#include "loop/profile.hpp"
#include "nn/device_tensor.hpp"
#include "rl/planner.hpp"

namespace boms::loop {

DistanceRows::DistanceRows(const dynamics::CandidateSet& set, const data::Dataset& q,
                           const distance::DistanceConfig& cfg, std::uint64_t seed)
    : cfg_(cfg), seed_(seed) {
  for (int i = 0; i < set.size(); ++i) models_.push_back(dynamics::load_model(set, i));
  stacked_ = std::make_unique<distance::StackedModels>(models_);
  auto gen = nn::make_generator(core::Rng(seed).derive(core::streams::distance_states).seed());
  auto idx = torch::randint(q.size(), {cfg.states}, gen, torch::kLong);
  auto all =
      torch::from_blob(const_cast<float*>(q.observations.data()), {q.size(), q.obs_dim}, torch::kFloat);
  states_ = nn::to_device(all.index_select(0, idx).clone());
  prev_ = rl::previous_actions(q).index_select(0, nn::to_device(idx));
}

Eigen::VectorXd DistanceRows::iteration_row(int c, const rl::PolicyPtr& policy, std::uint64_t t) const {
  const std::uint64_t dseed = core::Rng(seed_).derive(core::streams::distance, t).seed();
  return distance::distance_row(*stacked_, c, states_, rl::state_actions(policy, false, dseed), cfg_, dseed,
                                prev_);
}

Eigen::VectorXd DistanceRows::row(int c, const rl::PolicyPtr& policy, std::uint64_t seed,
                                  distance::DistanceKind kind) const {
  distance::DistanceConfig k = cfg_;
  k.kind = kind;
  return distance::distance_row(*stacked_, c, states_, rl::state_actions(policy, false, seed), k, seed,
                                prev_);
}

Eigen::VectorXd DistanceRows::row(int c, const rl::PolicyPtr& policy, std::uint64_t seed,
                                  const distance::DistanceConfig& cfg) const {
  const auto m = cfg.multistep_states;
  const bool fewer = cfg.rollout_length > 1 && m > 0 && m < states_.size(0);
  const torch::Tensor s = fewer ? states_.narrow(0, 0, m) : states_;
  const torch::Tensor p = fewer ? prev_.narrow(0, 0, m) : prev_;
  return distance::distance_row(*stacked_, c, s, rl::state_actions(policy, false, seed), cfg, seed, p);
}

Eigen::MatrixXd DistanceRows::matrix(const rl::PolicyPtr& policy, std::uint64_t seed,
                                     const distance::DistanceConfig& cfg) const {
  return distance::distance_matrix(*stacked_, states_, rl::state_actions(policy, false, seed), cfg, seed,
                                   prev_);
}

struct CandidateRows::Impl {
  dynamics::CandidateSet set;
  data::Dataset q;
  Profile profile;
  std::unique_ptr<PolicyCache> cache;
  std::unique_ptr<DistanceRows> rows;
};

CandidateRows::CandidateRows(const std::string& manifest, const std::string& dataset,
                             const std::string& profile, const std::string& kind,
                             const std::string& policies_dir, std::uint64_t seed, int expected_n)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.set = dynamics::CandidateSet::load(manifest);
  if (m.set.size() != expected_n)
    throw InputError(manifest, std::to_string(expected_n) + " candidates (as at init)",
                     std::to_string(m.set.size()) + ": the manifest changed");
  m.q = data::qlearning_view(data::read_d4rl(dataset));
  m.profile = load_profile(profile);
  m.cache = std::make_unique<PolicyCache>(policies_dir, m.set, m.q,
                                          learner_for(m.profile, envs::task_spec(m.set.task), kind), seed,
                                          m.profile.policy_seeds);
  m.rows = std::make_unique<DistanceRows>(m.set, m.q, m.profile.distance, seed);
}

CandidateRows::~CandidateRows() = default;

Eigen::VectorXd CandidateRows::row(int c, std::uint64_t stream) {
  return impl_->rows->iteration_row(c, impl_->cache->get_or_train(c), stream);
}

std::string CandidateRows::policy_file(int c) {
  impl_->cache->get_or_train(c);
  return impl_->cache->path(c);
}

}  // namespace boms::loop
