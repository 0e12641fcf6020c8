// Fitted Q Evaluation (Le et al. 2019), the paper's OPE baseline: fit Q^pi on
// the offline data with targets r + gamma (1 - terminal) Q_target(s', pi(s')),
// then estimate J = mean over the dataset's initial states of Q(s0, pi(s0)).
// States are normalized and rewards scaled by their std (by 1 when constant);
// targets are clipped to [min(0, r_min), max(0, r_max)] / (1 - gamma) (the 0
// because episodes terminate). The estimate is returned in the original
// reward units, as a discounted return.
#pragma once

#include <cstdint>
#include <vector>

#include "core/config.hpp"
#include "data/dataset.hpp"
#include "nn/layers.hpp"
#include "rl/configs.hpp"
#include "rl/policy.hpp"

namespace boms::rl {

struct FqeResult {
  double estimate = 0;  // discounted return, reward units
  int initial_states = 0;
  std::int64_t rows = 0;  // transitions fitted on
  double final_loss = 0;
};

// The deterministic actions of `policy` are evaluated (an actor: tanh of the
// mean; a planner: its plans with noise stream `seed`). They are computed once,
// for every target state; a policy whose actions are expensive (a planner)
// is evaluated on `expensive_rows` sampled transitions (and every initial
// state) instead of all of them: fewer rows to fit, one plan per state.
FqeResult fqe_estimate(const data::Dataset& d, Policy& policy, const FqeConfig& cfg, std::uint64_t seed,
                       int expensive_rows = 5000);
FqeResult fqe_estimate(const data::Dataset& d, const PolicyPtr& policy, const FqeConfig& cfg,
                       std::uint64_t seed, int expensive_rows = 5000);
FqeResult fqe_estimate(const data::Dataset& d, nn::TanhGaussianActor actor, const FqeConfig& cfg,
                       std::uint64_t seed);

// Indices of episode starts: row 0 and every row after a terminal or timeout.
std::vector<std::int64_t> initial_state_rows(const data::Dataset& d);

}  // namespace boms::rl
