// boms-full: every command of boms (BOMS, UAI 2025), with LibTorch and
// MuJoCo. `boms` (light_main.cpp) runs the selection service itself and hands
// everything else here.
#include "cli_common.hpp"
#include "nn/device.hpp"
#include "nn/threads.hpp"

int main(int argc, char** argv) {
  CLI::App app{"boms: Bayesian-optimization model selection for offline model-based RL"};
  boms::cli::GlobalOptions g;  // the one copy: commands get a const reference
  boms::cli::init_app(app, g);
  boms::cli::register_select(app, g);
  boms::cli::register_env(app, g);
  boms::cli::register_behavior(app, g);
  boms::cli::register_data(app, g);
  boms::cli::register_dynamics(app, g);
  boms::cli::register_run(app, g);
  boms::cli::register_mopo(app, g);
  boms::cli::register_policies(app, g);
  boms::cli::register_rambo(app, g);
  boms::cli::register_bench(app, g);
  boms::cli::register_bank(app, g);
  // Threads and the device are set here, once, for every command.
  return boms::cli::run_app(app, g, argc, argv, [](const boms::cli::GlobalOptions& o) {
    boms::nn::set_threads(o.threads);
    if (!o.device.empty()) boms::nn::set_device(o.device, "--device");
  });
}
