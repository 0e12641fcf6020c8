#include "core/error.hpp"

namespace boms {

Error::Error(std::string where, std::string expected, std::string found)
    : std::runtime_error(where + ": expected " + expected + ", found " + found),
      where_(std::move(where)),
      expected_(std::move(expected)),
      found_(std::move(found)) {}

void require(bool cond, const std::string& where, const std::string& expected, const std::string& found) {
  if (!cond) throw InputError(where, expected, found);
}

void require_config(bool cond, const std::string& where, const std::string& expected,
                    const std::string& found) {
  if (!cond) throw ConfigError(where, expected, found);
}

}  // namespace boms
