#include "dynamics/candidate_training.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/files.hpp"
#include "core/log.hpp"
#include "core/progress.hpp"
#include "core/rng.hpp"
#include "data/d4rl_hdf5.hpp"
#include "dynamics/candidates.hpp"
#include "envs/task.hpp"

namespace boms::dynamics {

namespace fs = std::filesystem;

namespace {

// The kept candidates of an unfinished seed, written after each epoch so a
// resumed training (train_ensemble's checkpoint) continues the same list.
void save_kept(const std::string& file, const std::vector<Candidate>& kept) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& c : kept)
    a.push_back({{"seed", c.seed},
                 {"epoch", c.epoch},
                 {"holdout_mse", c.holdout_mse},
                 {"file", c.file},
                 {"hash", c.hash}});
  core::write_file_atomic(file, a.dump(1) + "\n");
}

// The kept list up to the checkpointed epoch (later entries are recomputed).
std::vector<Candidate> load_kept(const std::string& file, int up_to_epoch) {
  std::vector<Candidate> kept;
  if (!fs::exists(file)) return kept;
  try {
    for (const auto& e : nlohmann::json::parse(std::ifstream(file))) {
      Candidate c;
      c.seed = e.at("seed").get<int>();
      c.epoch = e.at("epoch").get<int>();
      c.holdout_mse = e.at("holdout_mse").get<double>();
      c.file = e.at("file").get<std::string>();
      c.hash = e.at("hash").get<std::string>();
      if (c.epoch <= up_to_epoch) kept.push_back(c);
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file, "the kept candidates of an unfinished training (JSON)", e.what());
  }
  return kept;
}

}  // namespace

// Trains `seeds` ensembles on the dataset; keeps the last `keep_last` epochs
// of each; writes out/manifest.json. A seed whose folder has a finished
// marker is skipped; an unfinished one continues after its last checkpointed
// epoch (seedS/training-state.json, removed when the seed finishes), so an
// interrupted run loses at most one epoch.
CandidateSet train_candidates(const data::Dataset& raw, const envs::TaskSpec& task,
                              const std::string& dataset_path, const EnsembleConfig& cfg, int seeds,
                              int keep_last, std::uint64_t root_seed, const std::string& out) {
  const auto& spec = task;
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
      const std::string state = sdir + "/training-state.json", kept_file = sdir + "/kept.json";
      const int resumed = checkpointed_epoch(state);
      kept = load_kept(kept_file, resumed);
      if (resumed > 0) spdlog::info("seed {}: resuming after epoch {}", s, resumed);
      core::Progress progress("dynamics seed " + std::to_string(s), cfg.max_epochs > 0 ? cfg.max_epochs : 0,
                              "epochs");
      progress.set(resumed);
      train_ensemble(
          d, cfg, core::Rng(root_seed).derive(core::streams::dynamics, s).seed(),
          [&](const EpochReport& r, ProbabilisticEnsemble& m) {
            char name[32];
            std::snprintf(name, sizeof name, "epoch_%04d.pt", r.epoch);
            std::string file = sdir + "/" + name;
            save_candidate(m, file, s, r.epoch, r.elite_holdout_mse);
            kept.push_back({s, r.epoch, r.elite_holdout_mse,
                            std::string("seed") + std::to_string(s) + "/" + name, file_hash(file), ""});
            if (static_cast<int>(kept.size()) > keep_last) {
              fs::remove(out + "/" + kept.front().file);
              kept.erase(kept.begin());
            }
            save_kept(kept_file, kept);
            progress.set(r.epoch);
            spdlog::debug("seed {} epoch {}: train loss {:.4f}, elite holdout MSE {:.5f}", s, r.epoch,
                          r.train_loss, r.elite_holdout_mse);
          },
          state);
      progress.finish();
      CandidateSet one = set;
      one.candidates = kept;
      for (auto& c : one.candidates) c.file = fs::path(c.file).filename().string();
      one.save(done_marker);
      remove_training_state(state);
      fs::remove(kept_file);
      spdlog::info("seed {}: {} epochs, kept {}", s, kept.empty() ? 0 : kept.back().epoch, kept.size());
    }
    set.candidates.insert(set.candidates.end(), kept.begin(), kept.end());
  }
  set.save(out + "/manifest.json");
  return set;
}

}  // namespace boms::dynamics
