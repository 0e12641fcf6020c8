#include "cmd_inputs.hpp"

#include "cli_common.hpp"
#include "data/d4rl_hdf5.hpp"

namespace boms::cli {

Inputs load_inputs(const std::string& manifest, const std::string& dataset, const std::string& profile) {
  Inputs in;
  in.set = dynamics::CandidateSet::load(manifest);
  in.raw = data::read_d4rl(dataset);
  data::check_dims(in.raw, in.set.obs_dim, in.set.act_dim, dataset, in.set.task);
  in.q = data::qlearning_view(in.raw);
  in.profile = loop::load_profile(profile);
  return in;
}

}  // namespace boms::cli
