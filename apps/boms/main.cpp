// boms: active model selection for offline model-based RL (BOMS, UAI 2025).
#include <cstdio>
#include <exception>

#include "cli_common.hpp"
#include "core/error.hpp"
#include "session/session.hpp"

int main(int argc, char** argv) {
  CLI::App app{"boms: Bayesian-optimization model selection for offline model-based RL"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "boms 0.1.0");
  // Global options (--seed, --threads, ...) are accepted after the subcommand
  // too: a subcommand passes an option it does not know up to its parent.
  // Subcommands inherit this setting, so it is set before they are added.
  app.fallthrough();
  boms::cli::add_global_options(app);
  boms::cli::register_select(app);
  boms::cli::register_env(app);
  boms::cli::register_behavior(app);
  boms::cli::register_data(app);
  boms::cli::register_dynamics(app);
  boms::cli::register_run(app);
  boms::cli::register_mopo(app);
  boms::cli::register_policies(app);
  boms::cli::register_rambo(app);
  app.parse_complete_callback([] { boms::cli::apply_global_options(); });
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);  // prints help, the version, or the error
    return rc == 0 ? 0 : 2;       // a bad command line is bad input: exit 2, as every other
  } catch (const boms::session::DuplicateTell& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 3;  // distinct, so scripts retrying a tell can treat it as "already recorded"
  } catch (const boms::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
