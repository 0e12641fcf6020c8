#include "dynamics/ensemble_config.hpp"

#include <string>

#include "core/error.hpp"
#include "core/fields.hpp"

namespace boms::dynamics {

namespace {
const core::Fields<EnsembleConfig>& ensemble_fields() {
  using C = EnsembleConfig;
  using namespace core;
  static const Fields<C> f = Fields<C>()
                                 .add("members", &C::members, at_least(1))
                                 .add("elites", &C::elites, at_least(1))
                                 .add("hidden", &C::hidden, at_least(1).whole().says("positive integers"))
                                 .add("weight_decay", &C::weight_decay, at_least(0))
                                 .add("lr", &C::lr, above(0))
                                 .add("batch_size", &C::batch_size, above(0))
                                 .add("holdout_ratio", &C::holdout_ratio, between(0, 1, "()"))
                                 .add("holdout_cap", &C::holdout_cap, above(0))
                                 .add("improvement", &C::improvement, at_least(0))
                                 .add("patience", &C::patience, at_least(1))
                                 .add("max_epochs", &C::max_epochs, at_least(0).says(">= 0 (0: no cap)"))
                                 .add("min_epochs", &C::min_epochs, at_least(0))
                                 .add("logvar_coef", &C::logvar_coef, at_least(0))
                                 .add("learn_max_logvar", &C::learn_max_logvar);
  return f;
}
}  // namespace

EnsembleConfig ensemble_config_from_toml(const core::Config& t, EnsembleConfig c) {
  c = ensemble_fields().read(t, "dynamics", c);
  const std::string w = t.source() + ": dynamics.";
  require_config(c.elites <= c.members, w + "elites", "in [1, members]", std::to_string(c.elites));
  require_config(!c.hidden.empty(), w + "hidden", "at least one layer", "none");
  require_config(c.weight_decay.size() == c.hidden.size() + 1, w + "weight_decay",
                 std::to_string(c.hidden.size() + 1) + " values (one per layer)",
                 std::to_string(c.weight_decay.size()));
  return c;
}

}  // namespace boms::dynamics
