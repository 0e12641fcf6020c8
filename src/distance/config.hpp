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
};

}  // namespace boms::distance
