// Fuzzes the distance-file reader: a validated matrix/rows or a boms::Error.
#include <cmath>
#include <cstdint>
#include <string>

#include "core/error.hpp"
#include "session/distance_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    auto d = boms::session::parse_distances(std::string(reinterpret_cast<const char*>(data), size), "fuzz");
    if (d.full && !(d.full->allFinite() && (d.full->array() >= 0).all()))
      __builtin_trap();  // validation escaped
  } catch (const boms::Error&) {
  }
  return 0;
}
