// `boms policies influence`: how much a planner candidate's action comes
// from its model. A planner's action at a state is the softmax(kappa *
// score)-weighted mean of noisy samples of the shared BC prior
// (rl/planner.hpp); the candidate's model enters only through the scores,
// so with equal weights every candidate plans the same action for the same
// noise draws. At data states (with the data's previous action, as the BC
// prior was trained) every candidate plans under the same two noise draws,
// and the first planned actions are compared:
// - between: the action's standard deviation across candidates, same state
//   and draw (what the choice of model changes);
// - noise: one candidate's action's standard deviation across the two
//   draws (what the planner's own noise changes);
// - model share: between^2 / (between^2 + noise^2). Near 0, candidates act
//   alike beyond their noise and their returns cannot differ by much;
// - move: the plan against the equal-weight plan of the same draws (the
//   model's whole effect on the action, including what all candidates share);
// - prior gap: the plan against the prior's action tanh(logit);
// - ess: the weights' effective sample size 1 / sum w^2 over the population
//   (1: equal weights, the scores ignored; 1 / population: one trajectory).
// - zero-prev gap: the plan at the same state and draw with a previous
//   action of 0 (what a planner is asked at a state whose previous action
//   is not known; distance rows and FQE queried it so before 0.3.0 was
//   released) against the data's previous action;
// - action distance (i, j): the RMS gap between candidates i's and j's
//   actions at the same states and draws, a distance between the policies
//   themselves (is it the return gaps' ranking that a kernel needs?).
// Action distances are root mean squares over states and action dimensions
// (actions in (-1, 1)). Torch-free header.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "data/dataset.hpp"

namespace boms::rl {
class Policy;  // rl/policy.hpp
}

namespace boms::campaign {

struct CandidateInfluence {
  int candidate = -1;
  double move = 0, noise = 0, prior_gap = 0, ess = 0, zero_prev_gap = 0;
};

struct PlannerInfluence {
  int states = 0, population = 0, draws = 2;
  std::vector<CandidateInfluence> candidates;
  double between = 0, noise = 0, model_share = 0;
  double move = 0, prior_gap = 0, ess = 0, zero_prev_gap = 0;  // over every candidate's plans
  std::vector<std::vector<double>> action_distance;            // [k][l]: candidates ids[k] and ids[l]
};

// planners[k] is candidate ids[k]'s policy, each an rl::MppiPlanner (an
// InputError names one that is not); at least two. `states` data rows that
// continue an episode, drawn with stream "influence-states" of `seed`.
PlannerInfluence planner_influence(const std::vector<std::shared_ptr<rl::Policy>>& planners,
                                   const std::vector<int>& ids, const data::Dataset& data, int states,
                                   std::uint64_t seed);

// A table for the terminal, and the JSON of a results file (`command`: the line that made it).
std::string influence_table(const PlannerInfluence& r);
std::string influence_json(const PlannerInfluence& r, const std::string& command);

}  // namespace boms::campaign
