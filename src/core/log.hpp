// Logging to stderr through spdlog. Levels: trace, debug, info, warn, error, off.
#pragma once

#include <spdlog/spdlog.h>

#include <string>

namespace boms::core {

// Sets the global level from a name; an unknown name is an InputError.
void set_log_level(const std::string& level);
// True when --quiet was given: progress displays and info messages are off.
bool quiet();
void set_quiet(bool q);

}  // namespace boms::core
