// The settings of a model-induced distance (torch-free, for the variant table
// and the profile): what is compared, how the reward term is weighted, and
// how many steps the models are rolled.
#pragma once

namespace boms::distance {

enum class DistanceKind {
  paper,  // mean of norms (the paper)
  rms,    // sqrt of the mean of squared differences of the stacked [s', alpha r]: Euclidean, so RBF is PSD
};

struct DistanceConfig {
  DistanceKind kind = DistanceKind::paper;
  double alpha = 1.0;      // weight of the reward difference
  int rollout_length = 1;  // l: 1 = one-step (the paper); > 1 = multi-step ablation
  int chunk = 16;          // candidates per batched pass (memory bound)
  // The profile's [distance] table (loop::Profile::distance): how many states
  // the rows are taken on (the paper: 1000), and how many of them the
  // multi-step rows (l > 1) use, 0 meaning all. A multi-step row acts with
  // the policy at every step in every candidate's model, which for a
  // planner is l x N plans of the states: fewer states estimate the same
  // mean with more noise at a fraction of the cost.
  int states = 1000;
  int multistep_states = 0;
};

}  // namespace boms::distance
