// Options shared by every subcommand, and the registration of subcommands.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <functional>
#include <string>

namespace boms::cli {

struct GlobalOptions {
  std::uint64_t seed = 0;  // --seed: root of every random stream
  int threads = 0;         // --threads: 0 = the per-component default
  bool quiet = false;      // --quiet: no progress display, warnings only
  std::string log_level = "info";
  bool json = false;   // --json where supported
  std::string device;  // --device: cpu, cuda, cuda:N (empty: the profile's [run] device, else cpu)
};

// The global options live in each binary's main and reach the commands as
// a const reference given when they are registered: no command reads a
// global. Their values are read in the commands' callbacks, after parsing.
void add_global_options(CLI::App& app, GlobalOptions& g);
// Once the options are parsed: the log level, --quiet, then `hook` (the full
// binary sets threads and the compute device there; the light one has none).
void apply_global_options(const GlobalOptions& g, const std::function<void(const GlobalOptions&)>& hook);

// Parses and runs; bad input exits 2 (a repeated tell 3), other failures 1.
// NeedsFullBinary (cmd_select_models.hpp) passes through to the light main.
int run_app(CLI::App& app, const GlobalOptions& g, int argc, char** argv,
            const std::function<void(const GlobalOptions&)>& hook = {});
// The top-level app both binaries start from (global options into g, fallthrough).
void init_app(CLI::App& app, GlobalOptions& g);

// `text` as one word for a POSIX shell: as it is when it holds only
// characters no shell treats specially, else in single quotes (a quote inside
// written '\''), so a printed follow-up command can be pasted safely.
std::string shell_quote(const std::string& text);
// InputError naming `where` unless `text` is valid UTF-8 (journal records are JSON).
void require_utf8(const std::string& text, const std::string& where);

void register_select(CLI::App& app, const GlobalOptions& g);
void register_select_session(CLI::App* select, const GlobalOptions& g);  // init, next, tell, status, best
void register_env(CLI::App& app, const GlobalOptions& g);
void register_behavior(CLI::App& app, const GlobalOptions& g);
void register_data(CLI::App& app, const GlobalOptions& g);
void register_dynamics(CLI::App& app, const GlobalOptions& g);
void register_run(CLI::App& app, const GlobalOptions& g);
void register_mopo(CLI::App& app, const GlobalOptions& g);
void register_mopo_curves(CLI::App* mopo);  // its --seeds are the SAC seeds
void register_policies(CLI::App& app, const GlobalOptions& g);
void register_rambo(CLI::App& app, const GlobalOptions& g);
void register_bench(CLI::App& app, const GlobalOptions& g);  // bank replay (src/bank/)
void register_bank(CLI::App& app, const GlobalOptions& g);   // bank build (campaign/bank_build.hpp)

}  // namespace boms::cli
