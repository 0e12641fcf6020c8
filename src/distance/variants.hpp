// The one table of distance variants: every distance a bank stores, `boms
// bench --kernel` replays and `boms run --distance-policy` computes, with how
// its rows are made. The bank builder, the run, the bench and the help texts
// read it; a new variant is one entry here (plus its computation, when it is
// a new source). Torch-free.
#pragma once

#include <string>
#include <vector>

#include "distance/config.hpp"

namespace boms::distance {

struct DistanceVariant {
  enum class Source {
    own_policy,    // row i under candidate i's own policy (the paper's pi_t)
    fixed_policy,  // every row under one fixed policy, on rollouts in each model (the paper's ablations)
    weights,       // weight/bias distance, no policy (the paper's "Weight Bias" ablation)
  };
  std::string name;         // the bank's key and --kernel's value
  std::string description;  // for help texts and docs
  Source source;
  DistanceConfig config;  // kind, alpha, rollout length (own_policy and fixed_policy)
  std::string policy;     // fixed_policy / weights: the --distance-policy value (model-based, ..., weights)
};

const std::vector<DistanceVariant>& distance_variants();
// The variant by name; an unknown name is an InputError naming `where` and listing the known ones.
const DistanceVariant& distance_variant(const std::string& name, const std::string& where);
std::vector<std::string> distance_variant_names();                                // every variant, in order
std::vector<std::string> distance_variant_names(DistanceVariant::Source source);  // those of one source
// `boms run --distance-policy` values: "current" (pi_t) and each fixed policy's or weights' name.
std::vector<std::string> distance_policies();
// "paper (...), rms (...), ..." for a help text.
std::string distance_variant_help();

}  // namespace boms::distance
