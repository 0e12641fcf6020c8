#include "cli_common.hpp"

#ifndef BOMS_VERSION
#define BOMS_VERSION "unknown"
#endif

#include <cstdio>
#include <exception>
#include <filesystem>

#include "cmd_select_models.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "session/session.hpp"

namespace boms::cli {

void add_global_options(CLI::App& app, GlobalOptions& g) {
  app.add_option("--seed", g.seed, "Root random seed; every component derives its stream from it")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--threads", g.threads, "Worker threads (0: per-component default)")
      ->check(CLI::Range(0, 256))
      ->capture_default_str();
  app.add_flag("--quiet,-q", g.quiet, "No progress display; warnings and errors only");
  app.add_option("--device", g.device,
                 "Where networks train: cpu, cuda or cuda:N (default: the profile's [run] device, else cpu)");
  app.add_option("--log-level", g.log_level, "trace, debug, info, warn, error or off")->capture_default_str();
}

void apply_global_options(const GlobalOptions& g, const std::function<void(const GlobalOptions&)>& hook) {
  core::set_log_level(g.log_level);
  if (g.quiet) core::set_quiet(true);
  if (hook) hook(g);
}

void init_app(CLI::App& app, GlobalOptions& g) {
  app.require_subcommand(1);
  app.set_version_flag("--version", "boms " BOMS_VERSION);  // the CMake project version
  // Global options (--seed, --threads, ...) are accepted after the subcommand
  // too: a subcommand passes an option it does not know up to its parent.
  // Subcommands inherit this setting, so it is set before they are added.
  app.fallthrough();
  add_global_options(app, g);
}

std::string shell_quote(const std::string& text) {
  const bool plain = !text.empty() && text.find_first_not_of(
                                          "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
                                          "0123456789_./-=:,+@%") == std::string::npos;
  if (plain) return text;
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

void require_utf8(const std::string& text, const std::string& where) {
  std::size_t i = 0;
  while (i < text.size()) {
    const unsigned char c = text[i];
    const int len = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    bool ok = len > 0 && i + len <= text.size();
    for (int k = 1; ok && k < len; ++k) ok = (static_cast<unsigned char>(text[i + k]) >> 6) == 0x2;
    if (!ok) throw InputError(where, "UTF-8 text", "a byte that is not UTF-8 at offset " + std::to_string(i));
    i += len;
  }
}

int run_app(CLI::App& app, const GlobalOptions& g, int argc, char** argv,
            const std::function<void(const GlobalOptions&)>& hook) {
  app.parse_complete_callback([&g, &hook] { apply_global_options(g, hook); });
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);  // prints help, the version, or the error
    return rc == 0 ? 0 : 2;      // a bad command line is bad input: exit 2, as every other
  } catch (const NeedsFullBinary&) {
    throw;
  } catch (const session::DuplicateTell& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 3;  // distinct, so scripts retrying a tell can treat it as "already recorded"
  } catch (const Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::filesystem::filesystem_error& e) {
    // A path the system refuses (too long, a file where a folder goes, no permission): bad input.
    std::fprintf(stderr, "error: %s: expected a usable path, found: %s\n", e.path1().c_str(),
                 e.code().message().c_str());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace boms::cli
