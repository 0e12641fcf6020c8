// boms-full: every command of boms (BOMS, UAI 2025), with LibTorch and
// MuJoCo. `boms` (light_main.cpp) runs the selection service itself and hands
// everything else here.
#include "cli_common.hpp"
#include "nn/device.hpp"
#include "nn/threads.hpp"

int main(int argc, char** argv) {
  CLI::App app{"boms: Bayesian-optimization model selection for offline model-based RL"};
  boms::cli::init_app(app);
  // Threads and the device are set here, once, for every command.
  boms::cli::set_global_options_hook([] {
    boms::nn::set_threads(boms::cli::globals().threads);
    if (!boms::cli::globals().device.empty()) boms::nn::set_device(boms::cli::globals().device, "--device");
  });
  boms::cli::register_select(app);
  boms::cli::register_env(app);
  boms::cli::register_behavior(app);
  boms::cli::register_data(app);
  boms::cli::register_dynamics(app);
  boms::cli::register_run(app);
  boms::cli::register_mopo(app);
  boms::cli::register_policies(app);
  boms::cli::register_rambo(app);
  boms::cli::register_bench(app);
  boms::cli::register_bank(app);
  return boms::cli::run_app(app, argc, argv);
}
