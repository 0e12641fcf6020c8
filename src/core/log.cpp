#include "core/log.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>

#include <atomic>

#include "core/error.hpp"

namespace boms::core {

namespace {
std::atomic<bool> g_quiet{false};

void ensure_stderr_logger() {
  static bool done = [] {
    auto logger = spdlog::stderr_color_mt("boms");
    logger->set_pattern("[%H:%M:%S] %^%l%$ %v");
    spdlog::set_default_logger(logger);
    return true;
  }();
  (void)done;
}
}  // namespace

void set_log_level(const std::string& level) {
  ensure_stderr_logger();
  auto lvl = spdlog::level::from_str(level);
  if (lvl == spdlog::level::off && level != "off")
    throw InputError("--log-level", "one of trace, debug, info, warn, error, off", "'" + level + "'");
  spdlog::set_level(lvl);
}

bool quiet() { return g_quiet.load(); }
void set_quiet(bool q) {
  ensure_stderr_logger();
  g_quiet = q;
  if (q) spdlog::set_level(spdlog::level::warn);
}

}  // namespace boms::core
