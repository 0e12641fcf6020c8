#include "dynamics/candidate_training.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>

#include "core/claim.hpp"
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

// The kept candidates of a seed whose folder has its finished marker, their
// files relative to the set's folder; nullopt when it is not finished.
std::optional<std::vector<Candidate>> finished_seed(const std::string& sdir, int s) {
  const std::string done_marker = sdir + "/finished.json";
  if (!fs::exists(done_marker)) return std::nullopt;
  std::vector<Candidate> kept;
  for (auto& c : CandidateSet::load(done_marker).candidates) {
    c.file = "seed" + std::to_string(s) + "/" + fs::path(c.file).filename().string();
    kept.push_back(c);
  }
  return kept;
}

// Trains seed s's ensemble, continuing after its last checkpointed epoch, and
// writes its finished marker; returns its kept candidates.
std::vector<Candidate> train_seed(const data::Dataset& d, const EnsembleConfig& cfg, const CandidateSet& set,
                                  int s, int keep_last, std::uint64_t root_seed, const std::string& out) {
  const std::string sdir = out + "/seed" + std::to_string(s);
  fs::create_directories(sdir);
  const std::string state = sdir + "/training-state.json", kept_file = sdir + "/kept.json";
  const int resumed = checkpointed_epoch(state);
  std::vector<Candidate> kept = load_kept(kept_file, resumed);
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
        kept.push_back({s, r.epoch, r.elite_holdout_mse, std::string("seed") + std::to_string(s) + "/" + name,
                        file_hash(file), ""});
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
  one.save(sdir + "/finished.json");
  remove_training_state(state);
  fs::remove(kept_file);
  spdlog::info("seed {}: {} epochs, kept {}", s, kept.empty() ? 0 : kept.back().epoch, kept.size());
  return kept;
}

}  // namespace

// Trains `seeds` ensembles on the dataset; keeps the last `keep_last` epochs
// of each; writes out/manifest.json. A seed whose folder has a finished
// marker is skipped; an unfinished one continues after its last checkpointed
// epoch (seedS/training-state.json, removed when the seed finishes), so an
// interrupted run loses at most one epoch. Several processes may share `out`
// (a bank's workers): each seed is trained under a claim (out/seedS.claim),
// a process first trains the seeds no other holds, then waits for the others
// (or trains them, if their holder died), so W processes train W seeds at once.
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
  std::vector<std::optional<std::vector<Candidate>>> kept(seeds);
  for (int pass = 0; pass < 2; ++pass)  // 0: the seeds free to take; 1: wait for the rest
    for (int s = 0; s < seeds; ++s) {
      if (kept[s]) continue;
      const std::string sdir = out + "/seed" + std::to_string(s);
      if ((kept[s] = finished_seed(sdir, s))) {
        spdlog::info("seed {}: already trained ({} candidates)", s, kept[s]->size());
        continue;
      }
      core::FileClaim claim(sdir + ".claim", /*wait=*/pass == 1);
      if (!claim.held()) continue;
      if ((kept[s] = finished_seed(sdir, s)))
        spdlog::info("seed {}: trained by another process ({} candidates)", s, kept[s]->size());
      else
        kept[s] = train_seed(d, cfg, set, s, keep_last, root_seed, out);
    }
  for (const auto& k : kept) set.candidates.insert(set.candidates.end(), k->begin(), k->end());
  set.save(out + "/manifest.json");
  return set;
}

}  // namespace boms::dynamics
