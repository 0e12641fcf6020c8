// The model side of `boms select` (LibTorch): rows from the candidates'
// models under each candidate's policy, and the policies themselves.
#include "cmd_select_models.hpp"

#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "core/error.hpp"
#include "loop/candidate_rows.hpp"
#include "loop/profile.hpp"

namespace boms::cli {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class Models : public ModelBackend {
 public:
  explicit Models(const session::Session& s) {
    const json& p = s.init().at("provenance");
    // A `boms run` session keeps its policies in the run folder; a select session in its own.
    const std::string policies = p.contains("policies") ? p.at("policies").get<std::string>()
                                                        : (fs::path(s.dir()) / "policies").string();
    rows_ = std::make_unique<loop::CandidateRows>(
        p.at("manifest").get<std::string>(), p.at("dataset").get<std::string>(),
        p.at("profile").get<std::string>(), p.at("kind").get<std::string>(), policies,
        s.init().at("seed").get<std::uint64_t>(), s.n());
  }
  Eigen::VectorXd row(int c, std::uint64_t stream) override { return rows_->row(c, stream); }
  std::string policy_file(int c) override { return rows_->policy_file(c); }

 private:
  std::unique_ptr<loop::CandidateRows> rows_;
};

}  // namespace

std::unique_ptr<ModelBackend> model_backend(const session::Session& s) {
  const json& p = s.init().at("provenance");
  if (!p.is_object() || !p.contains("manifest") || p.value("distances", "") != "model") return nullptr;
  return std::make_unique<Models>(s);
}

void check_model_profile(const std::string& profile) { (void)loop::load_profile(profile); }

}  // namespace boms::cli
