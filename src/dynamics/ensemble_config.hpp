// Architecture and training settings of the probabilistic ensemble (no torch:
// manifests and profiles use it).
#pragma once

#include <vector>

#include "core/config.hpp"

namespace boms::dynamics {

struct EnsembleConfig {
  int members = 7;
  int elites = 5;
  std::vector<int> hidden{200, 200, 200, 200};
  std::vector<double> weight_decay{2.5e-5, 5e-5, 7.5e-5, 7.5e-5, 1e-4};  // per layer, last = output
  double lr = 1e-3;
  int batch_size = 256;
  double holdout_ratio = 0.2;
  int holdout_cap = 1000;
  double improvement = 0.01;  // a member improved when (best - current) / best > this
  int patience = 5;           // stop when no member improved for this many epochs
  int max_epochs = 0;         // 0: no cap
  int min_epochs = 0;         // train at least this many epochs (candidate sets need enough of them)
  double logvar_coef = 0.01;  // weight of (sum max_logvar - sum min_logvar)
  // false: the upper log-variance bound stays at its initial 0.5 (Adam turns the
  // bound term's small constant gradient into a steady downward drift that can
  // pin variances at the lower bound; docs/PROFILES.md).
  bool learn_max_logvar = true;
};
EnsembleConfig ensemble_config_from_toml(const core::Config& t, EnsembleConfig base = {});

}  // namespace boms::dynamics
