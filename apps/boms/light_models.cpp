// The light `boms` binary's answers where `boms select` needs models: hand
// the command to boms-full (light_main.cpp catches this).
#include <nlohmann/json.hpp>

#include "cmd_select_models.hpp"

namespace boms::cli {

std::unique_ptr<ModelBackend> model_backend(const session::Session& s) {
  const nlohmann::json& p = s.init().at("provenance");
  if (!p.is_object() || !p.contains("manifest") || p.value("distances", "") != "model") return nullptr;
  throw NeedsFullBinary();
}

void check_model_profile(const std::string&) { throw NeedsFullBinary(); }

}  // namespace boms::cli
