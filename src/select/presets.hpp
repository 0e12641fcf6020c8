// Named BOMS configurations, and reading a [select] table of a TOML profile.
#pragma once

#include <string>
#include <vector>

#include "core/config.hpp"
#include "select/selector.hpp"

namespace boms::select {

// "paper": zero mean (standardized returns), RBF on the distance, median
//          lengthscale, noise floor 1e-4, GP-UCB with Srinivas' beta_t,
//          recommend the best observed return (Algorithm 1).
// "tuned": our best settings, chosen by measurement (docs/SELECTION.md); it
//          uses the validation score as a GP covariate, so every candidate
//          needs an offline score (minus its holdout MSE) before the first ask.
//
// A preset's definition changes when it is re-tuned, and each change bumps
// kPresetGeneration. A session journal records the generation it was made
// under, so that reopening it rebuilds the selector it had: generation 1 is
// `tuned` without the covariate (boms 0.2 and earlier), 2 is the present one.
inline constexpr int kPresetGeneration = 2;
BomsConfig preset(const std::string& name, int generation = kPresetGeneration);
std::vector<std::string> preset_names();

// Starts from preset `base` (or the table's own `preset` key) of the given
// generation and applies the keys of `table`; unknown keys are errors
// (checked by the caller's Config::check_all_used()).
BomsConfig config_from_toml(const core::Config& table, const std::string& base = "paper",
                            int generation = kPresetGeneration);
// Every [select] key of `c` as TOML ("[select]\n..."): config_from_toml reads
// it back to `c` whatever the base preset (a session journal stores it).
std::string config_to_toml(const BomsConfig& c);
// TOML text with a [select] table (nothing else) over preset `base`; errors
// name `source`. Empty text: the preset itself.
BomsConfig config_from_text(const std::string& toml, const std::string& source,
                            const std::string& base = "paper", int generation = kPresetGeneration);

}  // namespace boms::select
