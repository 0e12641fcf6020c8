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
#include "dynamics/candidates.hpp"
#include "envs/task.hpp"
#include "nn/threads.hpp"

namespace boms::cli {

namespace fs = std::filesystem;

namespace {
struct DynOptions {
  std::string dataset, task, out, config;
  int seeds = 3, keep_last = 50, max_epochs = 0;
};
}  // namespace

// Trains `seeds` ensembles on the dataset; keeps the last `keep_last` epochs
// of each; writes out/manifest.json. A seed whose folder has a finished
// marker is skipped, so an interrupted run resumes at seed granularity.
dynamics::CandidateSet train_candidates(const data::Dataset& raw, const std::string& task, const std::string& dataset_path,
                                        const dynamics::EnsembleConfig& cfg, int seeds, int keep_last,
                                        std::uint64_t root_seed, const std::string& out) {
  const auto& spec = envs::task_spec(task);
  data::check_dims(raw, spec.obs_dim, spec.act_dim, dataset_path, spec.name);
  auto d = data::qlearning_view(raw);
  dynamics::CandidateSet set;
  set.task = spec.name;
  set.dataset = dataset_path;
  set.obs_dim = spec.obs_dim;
  set.act_dim = spec.act_dim;
  set.model = cfg;
  fs::create_directories(out);
  for (int s = 0; s < seeds; ++s) {
    std::string sdir = out + "/seed" + std::to_string(s);
    std::string done_marker = sdir + "/finished.json";
    std::vector<dynamics::Candidate> kept;
    if (fs::exists(done_marker)) {
      auto prev = dynamics::CandidateSet::load(done_marker);
      for (auto& c : prev.candidates) {
        c.file = "seed" + std::to_string(s) + "/" + fs::path(c.file).filename().string();
        kept.push_back(c);
      }
      spdlog::info("seed {}: already trained ({} candidates)", s, kept.size());
    } else {
      fs::create_directories(sdir);
      core::Progress progress("dynamics seed " + std::to_string(s), cfg.max_epochs > 0 ? cfg.max_epochs : 0, "epochs");
      dynamics::train_ensemble(d, cfg, core::Rng(root_seed).derive("dynamics", s).seed(),
                               [&](const dynamics::EpochReport& r, dynamics::ProbabilisticEnsemble& m) {
                                 char name[32];
                                 std::snprintf(name, sizeof name, "epoch_%04d.pt", r.epoch);
                                 std::string file = sdir + "/" + name;
                                 dynamics::save_candidate(m, file, s, r.epoch, r.elite_holdout_mse);
                                 kept.push_back({s, r.epoch, r.elite_holdout_mse, std::string("seed") + std::to_string(s) + "/" + name,
                                                 dynamics::file_hash(file)});
                                 if (static_cast<int>(kept.size()) > keep_last) {
                                   fs::remove(out + "/" + kept.front().file);
                                   kept.erase(kept.begin());
                                 }
                                 progress.set(r.epoch);
                                 spdlog::debug("seed {} epoch {}: train loss {:.4f}, elite holdout MSE {:.5f}", s, r.epoch,
                                               r.train_loss, r.elite_holdout_mse);
                               });
      progress.finish();
      dynamics::CandidateSet one = set;
      one.candidates = kept;
      for (auto& c : one.candidates) c.file = fs::path(c.file).filename().string();
      one.save(done_marker);
      spdlog::info("seed {}: {} epochs, kept {}", s, kept.empty() ? 0 : kept.back().epoch, kept.size());
    }
    set.candidates.insert(set.candidates.end(), kept.begin(), kept.end());
  }
  set.save(out + "/manifest.json");
  return set;
}

void register_dynamics(CLI::App& app) {
  auto* dyn = app.add_subcommand("dynamics", "Probabilistic dynamics ensembles; their checkpoints are the candidates");
  dyn->require_subcommand(1);
  auto o = std::make_shared<DynOptions>();
  auto* t = dyn->add_subcommand("train", "Train ensembles (one per seed), keep the last K epochs, write a manifest");
  t->add_option("--dataset", o->dataset, "D4RL-format .hdf5 file")->required();
  t->add_option("--task", o->task, "Task of the dataset (default: the file's metadata/task)");
  t->add_option("--seeds", o->seeds, "Training seeds")->check(CLI::Range(1, 1000))->capture_default_str();
  t->add_option("--keep-last", o->keep_last, "Checkpoints kept per seed")->check(CLI::Range(1, 100000))->capture_default_str();
  t->add_option("--max-epochs", o->max_epochs, "Cap on epochs per seed (0: stop rule only)")->check(CLI::NonNegativeNumber);
  t->add_option("--config", o->config, "TOML file with a [dynamics] table");
  t->add_option("--out", o->out, "Output folder (default runs/candidates-<dataset name>)");
  t->callback([o] {
    nn::set_threads(globals().threads);
    auto raw = data::read_d4rl(o->dataset);
    std::string task = o->task;
    if (task.empty()) {
      if (!raw.metadata.count("task"))
        throw InputError(o->dataset, "metadata/task, or --task", "neither");
      task = raw.metadata.at("task");
    }
    dynamics::EnsembleConfig cfg;
    if (!o->config.empty()) {
      auto c = core::Config::load_file(o->config);
      cfg = dynamics::ensemble_config_from_toml(c.section("dynamics"), cfg);
    }
    if (o->max_epochs > 0) cfg.max_epochs = o->max_epochs;
    std::string out = o->out.empty() ? "runs/candidates-" + fs::path(o->dataset).stem().string() : o->out;
    auto set = train_candidates(raw, task, o->dataset, cfg, o->seeds, o->keep_last, globals().seed, out);
    std::printf("%d candidates: %s/manifest.json\n", set.size(), out.c_str());
  });
}

}  // namespace boms::cli
