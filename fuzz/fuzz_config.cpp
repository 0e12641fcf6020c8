// Fuzzes the strict TOML config reader with the [select] and [dynamics]
// tables boms reads from profiles: values or a boms::Error; a [select] table
// that reads writes TOML that reads back to the same configuration.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "core/config.hpp"
#include "core/error.hpp"
#include "dynamics/ensemble_config.hpp"
#include "select/presets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    auto c = boms::core::Config::parse(std::string(reinterpret_cast<const char*>(data), size), "fuzz");
    const auto cfg = boms::select::config_from_toml(c.section("select"), "paper");
    if (boms::select::config_from_text(boms::select::config_to_toml(cfg), "round trip") != cfg) std::abort();
    (void)boms::dynamics::ensemble_config_from_toml(c.section("dynamics"));
    (void)c.get("name", std::string());
    (void)c.section("run").get("T", 10);
    c.check_all_used();
  } catch (const boms::Error&) {
  }
  return 0;
}
