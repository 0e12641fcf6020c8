// Fuzzes the candidate-manifest reader: a CandidateSet or a boms::Error.
#include <cstdint>
#include <string>

#include "core/error.hpp"
#include "dynamics/manifest.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    auto s =
        boms::dynamics::CandidateSet::parse(std::string(reinterpret_cast<const char*>(data), size), "fuzz");
    if (s.size() < 1 || s.obs_dim < 1 || s.model.elites > s.model.members)
      __builtin_trap();  // validation escaped
  } catch (const boms::Error&) {
  }
  return 0;
}
