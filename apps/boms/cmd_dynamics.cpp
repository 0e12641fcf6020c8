// `boms dynamics train`: probabilistic ensembles whose per-epoch checkpoints are the candidates.
#include <cstdio>
#include <filesystem>
#include <memory>

#include "cli_common.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "core/progress.hpp"
#include "data/d4rl_hdf5.hpp"
#include "dynamics/candidate_training.hpp"
#include "envs/task.hpp"

namespace boms::cli {

namespace fs = std::filesystem;

namespace {
struct DynOptions {
  std::string dataset, task, out, config;
  int seeds = 3, keep_last = 50, max_epochs = 0;
};
}  // namespace

void register_dynamics(CLI::App& app, const GlobalOptions& g) {
  auto* dyn = app.add_subcommand("dynamics",
                                 "Probabilistic dynamics ensembles; their checkpoints are the candidates");
  dyn->require_subcommand(1);
  auto o = std::make_shared<DynOptions>();
  auto* t = dyn->add_subcommand("train",
                                "Train ensembles (one per seed), keep the last K epochs, write a manifest");
  t->add_option("--dataset", o->dataset, "D4RL-format .hdf5 file")->required();
  t->add_option("--task", o->task, "Task of the dataset (default: the file's metadata/task)");
  t->add_option("--seeds", o->seeds, "Training seeds")->check(CLI::Range(1, 1000))->capture_default_str();
  t->add_option("--keep-last", o->keep_last, "Checkpoints kept per seed")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  t->add_option("--max-epochs", o->max_epochs, "Cap on epochs per seed (0: stop rule only)")
      ->check(CLI::NonNegativeNumber);
  t->add_option("--config", o->config, "TOML file with a [dynamics] table");
  t->add_option("--out", o->out, "Output folder (default runs/candidates-<dataset name>)");
  t->callback([o, &g] {
    auto raw = data::read_d4rl(o->dataset);
    std::string task = o->task;
    if (task.empty()) {
      if (!raw.metadata.count("task")) throw InputError(o->dataset, "metadata/task, or --task", "neither");
      task = raw.metadata.at("task");
    }
    dynamics::EnsembleConfig cfg;
    if (!o->config.empty()) {
      auto c = core::Config::load_file(o->config);
      cfg = dynamics::ensemble_config_from_toml(c.section("dynamics"), cfg);
    }
    if (o->max_epochs > 0) cfg.max_epochs = o->max_epochs;
    std::string out = o->out.empty() ? "runs/candidates-" + fs::path(o->dataset).stem().string() : o->out;
    auto set = dynamics::train_candidates(raw, envs::task_spec(task), o->dataset, cfg, o->seeds, o->keep_last,
                                          g.seed, out);
    std::printf("%d candidates: %s/manifest.json\n", set.size(), out.c_str());
  });
}

}  // namespace boms::cli
