// The one source of BOMS distance rows d(M_c, .) from candidate models, used
// by `boms run` and by model-backed `boms select` sessions: the candidates'
// ensembles stacked once, the distance states drawn once from the offline
// data (stream "distance-states" of the run seed), and each row under the
// policy learned on M_c with the seed of its named stream ("distance", i).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "data/dataset.hpp"
#include "distance/model_distance.hpp"
#include "dynamics/candidates.hpp"
#include "nn/layers.hpp"
#include "rl/policy.hpp"

namespace boms::loop {

class DistanceRows {
 public:
  // qlearning: the offline data the states are drawn from; cfg.states of
  // them; cfg (the profile's [distance]) is config(), the rows' defaults.
  DistanceRows(const dynamics::CandidateSet& set, const data::Dataset& qlearning,
               const distance::DistanceConfig& cfg, std::uint64_t seed);
  // The paper's row computed at iteration t of a run or a session: the
  // distance between M_c and every M_j on the states, with actions from
  // `policy` (pi_c: an actor's stochastic draws, a planner's plans from each
  // state's previous action in the data; rl::Policy::act_states), seeded by
  // the stream ("distance", t) of the rows' seed. The overloads below take
  // the row's seed itself.
  Eigen::VectorXd iteration_row(int c, const rl::PolicyPtr& policy, std::uint64_t t) const;
  // A row of another distance kind on seed `seed` (the oracle's paper and RMS matrices).
  Eigen::VectorXd row(int c, const rl::PolicyPtr& policy, std::uint64_t seed,
                      distance::DistanceKind kind) const;

  int n() const { return static_cast<int>(models_.size()); }
  const std::vector<dynamics::ProbabilisticEnsemble>& models() const { return models_; }
  const distance::StackedModels& stacked() const { return *stacked_; }
  const distance::DistanceConfig& config() const { return cfg_; }
  // A row under another distance configuration (kind, alpha, l), same
  // states; a multi-step one (l > 1) on the first cfg.multistep_states of
  // them when that is set.
  Eigen::VectorXd row(int c, const rl::PolicyPtr& policy, std::uint64_t seed,
                      const distance::DistanceConfig& cfg) const;
  // The whole N x N matrix under `policy` (one-step cfg), whose row c is row(c, policy, seed, cfg).
  Eigen::MatrixXd matrix(const rl::PolicyPtr& policy, std::uint64_t seed,
                         const distance::DistanceConfig& cfg) const;

 private:
  std::vector<dynamics::ProbabilisticEnsemble> models_;
  std::unique_ptr<distance::StackedModels> stacked_;
  torch::Tensor states_, prev_;  // the states and their previous actions in the data (rl::previous_actions)
  distance::DistanceConfig cfg_;
  std::uint64_t seed_;
};

}  // namespace boms::loop
