// The candidate set: saved dynamics models (the last K epochs of each training
// seed), listed in a JSON manifest with their seed, epoch, holdout MSE (the
// Validation baseline's score), file and content hash.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "dynamics/probabilistic_ensemble.hpp"

namespace boms::dynamics {

struct Candidate {
  int seed = 0;
  int epoch = 0;
  double holdout_mse = 0;  // mean over the elites, at that epoch
  std::string file;        // relative to the manifest's folder
  std::string hash;        // FNV-1a 64 of the file's bytes, hex
};

struct CandidateSet {
  std::string task;
  std::string dataset;  // the file the models were trained on
  int obs_dim = 0, act_dim = 0;
  EnsembleConfig model;  // architecture (members, elites, hidden)
  std::vector<Candidate> candidates;
  std::string dir;       // folder of the manifest (set by load/save)

  int size() const { return static_cast<int>(candidates.size()); }
  // Reads and validates a manifest; errors name the file and field.
  static CandidateSet load(const std::string& manifest_path);
  void save(const std::string& manifest_path);  // atomic
  // Loads candidate i, checking its hash and the task dims.
  ProbabilisticEnsemble load_model(int i) const;
  std::string path(int i) const;
};

std::string file_hash(const std::string& path);  // FNV-1a 64-bit, 16 hex digits

// Saves a model with its training metadata.
void save_candidate(ProbabilisticEnsemble& m, const std::string& path, int seed, int epoch, double holdout_mse);

}  // namespace boms::dynamics
