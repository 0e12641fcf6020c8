#include "dynamics/candidate_training.hpp"

#include "dynamics/candidates.hpp"

#include <cstdio>
#include <filesystem>

#include "core/log.hpp"
#include "core/progress.hpp"
#include "core/rng.hpp"
#include "data/d4rl_hdf5.hpp"
#include "envs/task.hpp"

namespace boms::dynamics {

namespace fs = std::filesystem;

// Trains `seeds` ensembles on the dataset; keeps the last `keep_last` epochs
// of each; writes out/manifest.json. A seed whose folder has a finished
// marker is skipped, so an interrupted run resumes at seed granularity.
CandidateSet train_candidates(const data::Dataset& raw, const std::string& task, const std::string& dataset_path,
                                        const EnsembleConfig& cfg, int seeds, int keep_last,
                                        std::uint64_t root_seed, const std::string& out) {
  const auto& spec = envs::task_spec(task);
  data::check_dims(raw, spec.obs_dim, spec.act_dim, dataset_path, spec.name);
  auto d = data::qlearning_view(raw);
  CandidateSet set;
  set.task = spec.name;
  set.dataset = dataset_path;
  set.obs_dim = spec.obs_dim;
  set.act_dim = spec.act_dim;
  set.model = cfg;
  fs::create_directories(out);
  for (int s = 0; s < seeds; ++s) {
    std::string sdir = out + "/seed" + std::to_string(s);
    std::string done_marker = sdir + "/finished.json";
    std::vector<Candidate> kept;
    if (fs::exists(done_marker)) {
      auto prev = CandidateSet::load(done_marker);
      for (auto& c : prev.candidates) {
        c.file = "seed" + std::to_string(s) + "/" + fs::path(c.file).filename().string();
        kept.push_back(c);
      }
      spdlog::info("seed {}: already trained ({} candidates)", s, kept.size());
    } else {
      fs::create_directories(sdir);
      core::Progress progress("dynamics seed " + std::to_string(s), cfg.max_epochs > 0 ? cfg.max_epochs : 0, "epochs");
      train_ensemble(d, cfg, core::Rng(root_seed).derive("dynamics", s).seed(),
                               [&](const EpochReport& r, ProbabilisticEnsemble& m) {
                                 char name[32];
                                 std::snprintf(name, sizeof name, "epoch_%04d.pt", r.epoch);
                                 std::string file = sdir + "/" + name;
                                 save_candidate(m, file, s, r.epoch, r.elite_holdout_mse);
                                 kept.push_back({s, r.epoch, r.elite_holdout_mse, std::string("seed") + std::to_string(s) + "/" + name,
                                                 file_hash(file)});
                                 if (static_cast<int>(kept.size()) > keep_last) {
                                   fs::remove(out + "/" + kept.front().file);
                                   kept.erase(kept.begin());
                                 }
                                 progress.set(r.epoch);
                                 spdlog::debug("seed {} epoch {}: train loss {:.4f}, elite holdout MSE {:.5f}", s, r.epoch,
                                               r.train_loss, r.elite_holdout_mse);
                               });
      progress.finish();
      CandidateSet one = set;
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

}  // namespace boms::dynamics
