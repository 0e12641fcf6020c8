// `boms run`: the live BOMS loop end to end (the main job).
#include <cstdio>
#include <memory>

#include "cli_common.hpp"
#include "data/paths.hpp"
#include "distance/variants.hpp"
#include "envs/task.hpp"
#include "loop/boms_run.hpp"
#include "loop/profile.hpp"

namespace boms::cli {

namespace {
// The oracle's lines: the candidates' spread, then each pick's regret, raw
// and normalized as in the paper (100 x regret / the best return), every
// pick valued at the oracle's K-episode mean. Random's figure is its exact
// expectation were its T evaluations the oracle's means (no noise), so it
// is a lower bound for Random with noisy evaluations.
void print_oracle(const loop::RunReport& r) {
  const auto norm = [&](double x) { return loop::paper_normalized_text(x, r.oracle_best); };
  std::printf("  oracle (every candidate online, not charged): best %.1f, median %.1f, worst %.1f\n",
              r.oracle_best, r.oracle_median, r.oracle_worst);
  std::printf("  regret of each pick at its oracle mean (normalized): BOMS %.1f (%s)", r.regret_boms,
              norm(r.regret_boms).c_str());
  if (r.validation_pick >= 0)
    std::printf(", Validation %.1f (%s), OPE %.1f (%s)", r.regret_validation,
                norm(r.regret_validation).c_str(), r.regret_ope, norm(r.regret_ope).c_str());
  std::printf("\n  Random with T = %d, were its evaluations noise-free (expected): %.1f (%s)\n", r.random_T,
              r.regret_random, norm(r.regret_random).c_str());
  if (!(r.oracle_best > 0))
    std::printf(
        "  (normalized regret n/a: the best oracle mean is <= 0, and the paper's normalization puts 100 "
        "at a return of 0)\n");
}
}  // namespace

void register_run(CLI::App& app, const GlobalOptions& g) {
  auto o = std::make_shared<loop::RunOptions>();
  auto* run = app.add_subcommand(
      "run", "BOMS end to end: dataset, candidates, T iterations, report (default: hopper-medium, quick)");
  run->add_option("--task", o->task, envs::name_list(envs::task_names()))->capture_default_str();
  run->add_option("--kind", o->kind, "Dataset kind (each task's own: boms env info TASK)")
      ->check(CLI::IsMember(std::vector<std::string>(std::begin(data::kKinds), std::end(data::kKinds))))
      ->capture_default_str();
  run->add_option("--profile", o->profile, envs::name_list(loop::profile_names()) + ", or a .toml path")
      ->capture_default_str();
  run->add_option("--T", o->iterations, "Selection iterations (default: the profile's)")
      ->check(CLI::Range(1, 100000));
  run->add_option("--episodes,-K", o->episodes, "Episodes per evaluation (default: the profile's)")
      ->check(CLI::Range(1, 100000));
  run->add_option("--dataset", o->dataset_file, "A D4RL .hdf5 file instead of making the dataset");
  run->add_option("--candidates", o->manifest, "A candidate manifest (bring your own checkpoints)");
  run->add_option("--name", o->name, "Run folder name under --runs-dir (default TASK-KIND-PROFILE-sSEED)");
  run->add_option("--runs-dir", o->runs_dir, "Where run folders go")->capture_default_str();
  run->add_option("--data-dir", o->data_dir, "Dataset cache");
  run->add_flag("--resume", o->resume, "Continue an interrupted run from its last completed iteration");
  run->add_flag("!--no-baselines", o->baselines, "Skip the Validation and OPE picks of the report");
  run->add_option(
         "--distance-policy", o->distance_policy,
         "Distance actions: current (pi_t, BOMS) or a fixed-policy ablation (10 rollouts x 100 steps per "
         "model) or weights: " +
             envs::name_list(distance::distance_policies()))
      ->check(CLI::IsMember(distance::distance_policies()))
      ->capture_default_str();
  run->add_flag("--oracle", o->oracle,
                "Also evaluate every candidate's policy online and compute the full N x N distance matrices "
                "(for regret and the spread of true returns; not charged to BOMS); profiles with [run] "
                "oracle = true (quick) do so by default");
  run->add_flag("--no-oracle", o->no_oracle, "No oracle, even where the profile asks for one");
  run->callback([o, &g] {
    o->seed = g.seed;
    auto r = loop::run_boms(*o);
    const auto& spec = envs::task_spec(o->task);
    std::printf("\nBOMS on %s-%s: %d candidates, %d iterations\n", o->task.c_str(), o->kind.c_str(),
                r.candidates, r.iterations);
    std::printf("  chosen candidate %d: online return %.1f (%s %.1f)\n", r.chosen, r.chosen_return,
                spec.score_name, r.chosen_normalized);
    if (spec.hooks)
      std::printf("  success rate of the chosen candidate's episodes: %.2f\n", r.chosen_success);
    std::printf("  budget: %lld transitions (%.2f%% of the dataset)\n", (long long)r.budget_transitions,
                r.budget_percent);
    if (r.validation_pick >= 0)
      std::printf(
          "  Validation would pick %d: return %.1f; OPE (FQE) would pick %d: return %.1f (not charged)\n",
          r.validation_pick, r.validation_return, r.ope_pick, r.ope_return);
    if (r.validation_pick >= 0 && spec.hooks)
      std::printf("  their success rates: Validation %.2f, OPE %.2f\n", r.validation_success, r.ope_success);
    if (r.has_oracle) print_oracle(r);
    std::printf(
        "  time: dataset %.0fs, dynamics %.0fs, policies %.0fs, evaluation %.0fs, distances %.0fs, baselines "
        "%.0fs\n",
        r.seconds_dataset, r.seconds_dynamics, r.seconds_policies, r.seconds_evaluation, r.seconds_distance,
        r.seconds_baselines);
    if (r.has_oracle) std::printf("  oracle: %.0fs (not charged)\n", r.seconds_oracle);
    std::printf("  %s/report.md, iterations.jsonl, summary.json, returns.png\n", r.dir.c_str());
    std::printf("  session (the run's journal): boms select status %s\n",
                shell_quote(r.dir + "/session").c_str());
  });
}

}  // namespace boms::cli
