// The model side of `boms select` (LibTorch): rows from the candidates'
// models under each candidate's policy, and the policies themselves.
#include "cmd_select_models.hpp"

#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "core/error.hpp"
#include "data/d4rl_hdf5.hpp"
#include "dynamics/manifest.hpp"
#include "loop/distance_rows.hpp"
#include "loop/policy_cache.hpp"
#include "loop/profile.hpp"
#include "nn/threads.hpp"

namespace boms::cli {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class Models : public ModelBackend {
 public:
  explicit Models(const session::Session& s) {
    const json& p = s.init().at("provenance");
    nn::set_threads(globals().threads);
    set_ = dynamics::CandidateSet::load(p.at("manifest").get<std::string>());
    if (set_.size() != s.n())
      throw InputError(p.at("manifest").get<std::string>(), std::to_string(s.n()) + " candidates (as at init)",
                       std::to_string(set_.size()) + ": the manifest changed");
    q_ = data::qlearning_view(data::read_d4rl(p.at("dataset").get<std::string>()));
    profile_ = loop::load_profile(p.at("profile").get<std::string>());
    const std::uint64_t seed = s.init().at("seed").get<std::uint64_t>();
    // A `boms run` session keeps its policies in the run folder; a select session in its own.
    const std::string policies = p.contains("policies") ? p.at("policies").get<std::string>()
                                                        : (fs::path(s.dir()) / "policies").string();
    const std::string kind = p.at("kind").get<std::string>();
    cache_ = std::make_unique<loop::PolicyCache>(policies, set_, q_, loop::learner_for(profile_, set_.task, kind), seed);
    rows_ = std::make_unique<loop::DistanceRows>(set_, q_, profile_.distance_states, profile_.distance_alpha, seed);
  }
  Eigen::VectorXd row(int c, std::uint64_t stream) override { return rows_->row(c, cache_->get_or_train(c), stream); }
  std::string policy_file(int c) override {
    cache_->get_or_train(c);
    return cache_->path(c);
  }

 private:
  dynamics::CandidateSet set_;
  data::Dataset q_;
  loop::Profile profile_;
  std::unique_ptr<loop::PolicyCache> cache_;
  std::unique_ptr<loop::DistanceRows> rows_;
};

}  // namespace

std::unique_ptr<ModelBackend> model_backend(const session::Session& s) {
  const json& p = s.init().at("provenance");
  if (!p.is_object() || !p.contains("manifest") || p.value("distances", "") != "model") return nullptr;
  return std::make_unique<Models>(s);
}

void check_model_profile(const std::string& profile) { (void)loop::load_profile(profile); }

}  // namespace boms::cli
