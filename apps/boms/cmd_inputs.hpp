// What the candidate-set commands (mopo, policies, rambo) start from: the
// candidate set, its dataset (dims checked; raw and the Q-learning view) and a profile.
#pragma once

#include <string>

#include "data/dataset.hpp"
#include "dynamics/manifest.hpp"
#include "loop/profile.hpp"

namespace boms::cli {

struct Inputs {
  dynamics::CandidateSet set;
  data::Dataset raw, q;
  loop::Profile profile;
};
Inputs load_inputs(const std::string& manifest, const std::string& dataset, const std::string& profile);

}  // namespace boms::cli
