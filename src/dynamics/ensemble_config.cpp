#include "dynamics/ensemble_config.hpp"

#include <string>

#include "core/error.hpp"

namespace boms::dynamics {

EnsembleConfig ensemble_config_from_toml(const core::Config& t, EnsembleConfig c) {
  c.members = t.get("members", c.members);
  c.elites = t.get("elites", c.elites);
  std::vector<double> h(c.hidden.begin(), c.hidden.end());
  h = t.get("hidden", h);
  c.hidden.assign(h.begin(), h.end());
  c.weight_decay = t.get("weight_decay", c.weight_decay);
  c.lr = t.get("lr", c.lr);
  c.batch_size = t.get("batch_size", c.batch_size);
  c.holdout_ratio = t.get("holdout_ratio", c.holdout_ratio);
  c.holdout_cap = t.get("holdout_cap", c.holdout_cap);
  c.improvement = t.get("improvement", c.improvement);
  c.patience = t.get("patience", c.patience);
  c.max_epochs = t.get("max_epochs", c.max_epochs);
  c.min_epochs = t.get("min_epochs", c.min_epochs);
  c.logvar_coef = t.get("logvar_coef", c.logvar_coef);
  c.learn_max_logvar = t.get("learn_max_logvar", c.learn_max_logvar);
  const std::string w = t.source() + ": dynamics.";
  require_config(c.members >= 1, w + "members", ">= 1", std::to_string(c.members));
  require_config(c.elites >= 1 && c.elites <= c.members, w + "elites", "in [1, members]",
                 std::to_string(c.elites));
  require_config(!c.hidden.empty(), w + "hidden", "at least one layer", "none");
  require_config(c.weight_decay.size() == c.hidden.size() + 1, w + "weight_decay",
                 std::to_string(c.hidden.size() + 1) + " values (one per layer)",
                 std::to_string(c.weight_decay.size()));
  require_config(c.holdout_ratio > 0 && c.holdout_ratio < 1, w + "holdout_ratio", "in (0, 1)",
                 std::to_string(c.holdout_ratio));
  return c;
}

}  // namespace boms::dynamics
