// The candidate set: saved dynamics models (the last K epochs of each training
// seed), listed in a JSON manifest with their seed, epoch, holdout MSE (the
// Validation baseline's score), file and content hash. No torch here: the
// selection service and the fuzz targets read manifests too.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "dynamics/ensemble_config.hpp"

namespace boms::dynamics {

struct Candidate {
  int seed = 0;
  int epoch = 0;
  double holdout_mse = 0;  // mean over the elites, at that epoch
  std::string file;        // relative to the manifest's folder
  std::string hash;        // FNV-1a 64 of the file's bytes, hex
  std::string policy;      // optional: the policy that goes with this model (RAMBO), relative path
};

struct CandidateSet {
  std::string task;
  std::string dataset;  // the file the models were trained on
  int obs_dim = 0, act_dim = 0;
  EnsembleConfig model;  // architecture (members, elites, hidden)
  std::vector<Candidate> candidates;
  std::string dir;  // folder of the manifest (set by load/save)

  int size() const { return static_cast<int>(candidates.size()); }
  // Reads and validates a manifest; errors name the file and field.
  static CandidateSet load(const std::string& manifest_path);
  // Parses manifest text; `source` names it in errors. dir is left empty.
  static CandidateSet parse(const std::string& text, const std::string& source);
  void save(const std::string& manifest_path);  // atomic
  std::string path(int i) const;
  std::string policy_path(int i) const;  // "" when the candidate has no policy of its own
  // The Validation baseline's pick: the candidate with the lowest holdout MSE
  // (the first of ties); InputError for an empty set.
  int lowest_holdout_mse() const;
  // Validation's score of every candidate: minus its holdout MSE (higher is better),
  // known before any policy is trained.
  std::vector<double> validation_scores() const;
};

std::string file_hash(const std::string& path);  // FNV-1a 64-bit, 16 hex digits

}  // namespace boms::dynamics
