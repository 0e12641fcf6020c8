#include "loop/policy_cache.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <memory>
#include <sstream>

#include "core/claim.hpp"
#include "core/error.hpp"
#include "core/hash.hpp"
#include "core/log.hpp"
#include "core/rng.hpp"
#include "dynamics/candidates.hpp"
#include "envs/task.hpp"
#include "nn/layers.hpp"
#include "rl/actor_file.hpp"
#include "rl/policy.hpp"
#include "rl/policy_learner.hpp"
#include "rl/sac.hpp"

namespace boms::loop {

namespace fs = std::filesystem;

std::string mopo_config_hash(const rl::MopoConfig& c) {
  return core::hex16(core::fnv1a(rl::MopoLearner(c).settings()));
}

std::uint64_t mopo_policy_seed(std::uint64_t seed, const std::string& candidate_hash) {
  return core::Rng(seed).derive(core::streams::mopo_policy, candidate_hash).seed();
}

std::uint64_t policy_seed(std::uint64_t seed, const std::string& candidate_hash, rl::PolicySeeds mode) {
  if (mode == rl::PolicySeeds::shared) return core::Rng(seed).derive(core::streams::policy_shared).seed();
  return mopo_policy_seed(seed, candidate_hash);
}

std::string policy_seeds_name(rl::PolicySeeds mode) {
  return mode == rl::PolicySeeds::shared ? "shared" : "per-candidate";
}

rl::PolicySeeds policy_seeds_from_name(const std::string& name, const std::string& where) {
  if (name == "shared") return rl::PolicySeeds::shared;
  if (name == "per-candidate") return rl::PolicySeeds::per_candidate;
  throw ConfigError(where, "shared or per-candidate", "'" + name + "'");
}

namespace {
// The cache key of a learner's policies: per-candidate keeps the key of boms
// before 0.3 (its files stay valid), shared adds the mode to what is hashed.
std::string cache_key(const rl::PolicyLearner& learner, rl::PolicySeeds seeds) {
  std::string text = learner.settings();
  if (seeds == rl::PolicySeeds::shared) text += "\nseeds = shared";
  return core::hex16(core::fnv1a(text));
}
}  // namespace

PolicyCache::PolicyCache(std::string dir, const dynamics::CandidateSet& set, const data::Dataset& q,
                         std::shared_ptr<const rl::PolicyLearner> learner, std::uint64_t seed,
                         rl::PolicySeeds seeds)
    : dir_(std::move(dir)),
      cfg_hash_(cache_key(*learner, seeds)),
      set_(set),
      task_(&envs::task_spec(set.task)),
      data_(q),
      learner_(std::move(learner)),
      seed_(seed),
      seeds_(seeds) {
  fs::create_directories(dir_);
  learner_->use_folder(dir_);
}

PolicyCache::PolicyCache(std::string dir, const dynamics::CandidateSet& set, const data::Dataset& q,
                         rl::MopoConfig cfg, std::uint64_t seed, rl::PolicySeeds seeds)
    : PolicyCache(std::move(dir), set, q, std::make_shared<rl::MopoLearner>(std::move(cfg)), seed, seeds) {}

std::uint64_t PolicyCache::seed_of(int i) const {
  return policy_seed(seed_, set_.candidates.at(i).hash, seeds_);
}

std::string PolicyCache::path(int i) const {
  if (!set_.candidates.at(i).policy.empty())
    return set_.policy_path(i);  // the candidate brings its policy (RAMBO)
  return dir_ + "/" + set_.candidates.at(i).hash + "-" + cfg_hash_ + learner_->file_suffix();
}

bool PolicyCache::has(int i) const { return fs::exists(path(i)); }

std::string PolicyCache::batch_state_dir(const std::vector<int>& candidates) const {
  core::Fnv1a h;
  h.add(cfg_hash_).add(std::to_string(seed_));
  for (int i : candidates) h.add("/").add(set_.candidates.at(i).hash);
  return dir_ + "/batch-" + core::hex16(h.value()) + ".state";
}

using Claim = core::FileClaim;  // an flock on PATH.claim while one process trains a candidate's policy

void PolicyCache::require_trainable(int i) const {
  if (!set_.candidates.at(i).policy.empty())  // it brings its own policy (RAMBO), which is missing
    throw IoError(path(i), "the policy file candidate " + std::to_string(i) + " of the manifest names",
                  "no such file");
}

std::shared_ptr<rl::Policy> PolicyCache::load(int i) const {
  const std::string p = path(i);
  if (!set_.candidates.at(i).policy.empty())  // the candidate's own policy (RAMBO): an actor file
    return rl::make_actor_policy(rl::load_actor_file(p, set_.obs_dim, set_.act_dim));
  return learner_->load(p, *task_, set_.obs_dim, set_.act_dim,
                        [this, i] { return dynamics::load_model(set_, i); });
}

std::shared_ptr<rl::Policy> PolicyCache::get_or_train(int i) {
  std::string p = path(i);
  if (fs::exists(p)) return load(i);
  require_trainable(i);
  Claim claim(p + ".claim", /*wait=*/true);  // another process may be training it right now
  if (fs::exists(p)) return load(i);
  return train(i);
}

void PolicyCache::save(int i, const rl::LearnedPolicy& p) const {
  learner_->save(p, path(i), set_.obs_dim, set_.act_dim,
                 {{"task", set_.task},
                  {"candidate_hash", set_.candidates[i].hash},
                  {"method", learner_->method()},
                  {"mopo_config", cfg_hash_},
                  {"seeds", policy_seeds_name(seeds_)}});
}

std::shared_ptr<rl::Policy> PolicyCache::train(int i) {
  auto t0 = std::chrono::steady_clock::now();
  rl::LearnedPolicy p = learner_->train(*task_, data_, dynamics::load_model(set_, i), seed_of(i));
  save(i, p);
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  seconds_ += s;
  ++trained_;
  spdlog::info("candidate {} (seed {}, epoch {}): {} policy trained in {:.1f}s, penalty {:.3f}", i,
               set_.candidates[i].seed, set_.candidates[i].epoch, learner_->method(), s, p.mean_penalty);
  return p.policy;
}

std::vector<int> PolicyCache::train_batch_unless_claimed(const std::vector<int>& candidates) {
  std::vector<std::unique_ptr<Claim>> claims;
  std::vector<int> mine;
  for (int i : candidates) {
    if (has(i)) continue;
    require_trainable(i);
    auto c = std::make_unique<Claim>(path(i) + ".claim", /*wait=*/false);
    if (!c->held() || has(i)) continue;
    claims.push_back(std::move(c));
    mine.push_back(i);
  }
  if (mine.empty()) return mine;
  if (mine.size() == 1) {
    train(mine[0]);
    return mine;
  }
  auto t0 = std::chrono::steady_clock::now();
  std::vector<dynamics::ProbabilisticEnsemble> models;
  std::vector<std::uint64_t> seeds;
  for (int i : mine) {
    models.push_back(dynamics::load_model(set_, i));
    seeds.push_back(seed_of(i));
  }
  const std::string state = batch_state_dir(mine);
  rl::BatchTraining how{state, learner_->method() + ", candidates " + std::to_string(mine.front()) + "-" +
                                   std::to_string(mine.back()) + " stacked"};
  auto learned = learner_->train_batch(*task_, data_, std::move(models), seeds, how);
  for (std::size_t k = 0; k < mine.size(); ++k) save(mine[k], learned[k]);
  std::error_code ec;
  fs::remove_all(state, ec);  // every policy is saved: the batch's state is not needed any more
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  seconds_ += s;
  trained_ += static_cast<int>(mine.size());
  spdlog::info("{} {} policies trained together in {:.1f}s ({:.1f}s each)", mine.size(), learner_->method(),
               s, s / mine.size());
  return mine;
}

bool PolicyCache::train_unless_claimed(int i) {
  if (has(i)) return false;
  require_trainable(i);
  Claim claim(path(i) + ".claim", /*wait=*/false);
  if (!claim.held() || has(i)) return false;  // another process is on it, or it finished meanwhile
  train(i);
  return true;
}

}  // namespace boms::loop
