// `boms select ...`: the selection core on its own.
#include <cstdio>
#include <memory>
#include <vector>

#include "cli_common.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "core/progress.hpp"
#include "core/rng.hpp"
#include "select/presets.hpp"
#include "select/synthetic.hpp"

namespace boms::cli {

namespace {

struct DemoOptions {
  int candidates = 150;
  int iterations = 20;
  int episodes = 5;
  int trials = 20;
  int dim = 2;
  int batch = 1;  // candidates per round
  double noise = 300.0;
  std::string preset = "paper";
  std::string config;  // TOML with a [select] table
};

void run_demo(const DemoOptions& o, std::uint64_t seed) {
  using namespace boms::select;
  BomsConfig cfg = preset(o.preset);
  std::string label = o.preset;
  if (!o.config.empty()) {
    auto c = core::Config::load_file(o.config);
    cfg = config_from_toml(c.section("select"), o.preset);
    c.check_all_used();
    label = o.config;
  }
  if (cfg.score_prior > 0) {  // e.g. preset tuned's validation covariate
    spdlog::warn(
        "select demo: the synthetic candidates have no offline score (no holdout MSE, no FQE), so the "
        "score covariate is off here (score_prior {} -> 0)",
        cfg.score_prior);
    cfg.score_prior = 0;
    label += ", no score covariate";
  }
  core::Rng root(seed);
  std::vector<double> boms_sum(o.iterations, 0.0), rand_sum(o.iterations, 0.0);
  core::Progress progress("select demo", o.trials, "trials");
  for (int k = 0; k < o.trials; ++k) {
    core::Rng prng = root.derive(core::streams::problem, k);
    SyntheticProblem p = SyntheticProblem::make(o.candidates, o.dim, o.noise, prng);
    BomsSelector b(p.n(), cfg, root.derive(core::streams::boms, k));
    RandomSelector r(p.n(), root.derive(core::streams::random, k));
    core::Rng eb = root.derive(core::streams::eval, k),
              er = root.derive(core::streams::eval, k);  // same noise stream for both
    auto rb = run_batch_trial(b, p, p.distances, o.iterations, o.batch, o.episodes, eb);
    auto rr = run_batch_trial(r, p, p.distances, o.iterations, o.batch, o.episodes, er);
    for (int t = 0; t < o.iterations; ++t) {
      boms_sum[t] += rb[t];
      rand_sum[t] += rr[t];
    }
    progress.advance();
  }
  progress.finish();
  std::printf("Synthetic candidate set: N=%d, hidden %d-d embedding, returns in [0, 3000],\n", o.candidates,
              o.dim);
  std::printf("episode noise std %.0f, %d episodes per evaluation, %d trials, preset '%s', seed %llu.\n",
              o.noise, o.episodes, o.trials, label.c_str(), (unsigned long long)seed);
  if (o.batch == 1) {
    std::printf("Mean inference regret of the recommendation after iteration t:\n\n");
    std::printf("%4s  %12s  %12s\n", "t", "BOMS", "Random");
  } else {
    std::printf("Batches of %d (kriging believer), told together; mean inference regret after round t\n",
                o.batch);
    std::printf("(evaluations = %d t):\n\n", o.batch);
    std::printf("%4s  %11s  %12s  %12s\n", "t", "evaluations", "BOMS", "Random");
  }
  for (int t = 0; t < o.iterations; ++t) {
    if (o.batch == 1)
      std::printf("%4d  %12.1f  %12.1f\n", t + 1, boms_sum[t] / o.trials, rand_sum[t] / o.trials);
    else
      std::printf("%4d  %11d  %12.1f  %12.1f\n", t + 1, (t + 1) * o.batch, boms_sum[t] / o.trials,
                  rand_sum[t] / o.trials);
  }
}

}  // namespace

void register_select(CLI::App& app, const GlobalOptions& g) {
  auto* sel = app.add_subcommand("select", "The selection core: GP, kernels, acquisitions, ask/tell");
  sel->require_subcommand(1);
  auto o = std::make_shared<DemoOptions>();
  auto* demo =
      sel->add_subcommand("demo", "BOMS vs Random on a synthetic candidate set, regret per iteration");
  demo->add_option("--candidates,-N", o->candidates, "Number of candidates")
      ->check(CLI::Range(2, 100000))
      ->capture_default_str();
  demo->add_option("--T", o->iterations, "Selection iterations (rounds, with --batch) per trial")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  demo->add_option("--episodes,-K", o->episodes, "Episodes per evaluation")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  demo->add_option("--trials", o->trials, "Independent trials")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  demo->add_option("--batch", o->batch, "Candidates asked and evaluated per round (batch selection)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  demo->add_option("--dim", o->dim, "Dimension of the hidden embedding")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  demo->add_option("--noise", o->noise, "Std of one episode return")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  demo->add_option("--preset", o->preset, "BOMS preset: paper, tuned or authors")
      ->check(CLI::IsMember(select::preset_names()))
      ->capture_default_str();
  demo->add_option("--config", o->config, "TOML file with a [select] table (over --preset)");
  demo->callback([o, &g] {
    require(o->batch <= o->candidates, "--batch",
            "at most --candidates (" + std::to_string(o->candidates) + ")", std::to_string(o->batch));
    run_demo(*o, g.seed);
  });
  register_select_session(sel, g);
}

}  // namespace boms::cli
