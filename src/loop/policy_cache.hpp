// Policies per candidate (MOPO, RAMBO, ...: an rl::PolicyLearner), trained
// only when a selector picks the candidate, stored on disk keyed by the
// candidate's content hash and a hash of the learner's settings, so a
// restarted run reuses them.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "data/dataset.hpp"
#include "dynamics/manifest.hpp"
#include "envs/task.hpp"
#include "nn/fwd.hpp"
#include "rl/configs.hpp"

namespace boms::rl {
class PolicyLearner;  // rl/policy_learner.hpp
struct LearnedPolicy;
class Policy;  // rl/policy.hpp
}  // namespace boms::rl

namespace boms::loop {

class PolicyCache {
 public:
  // seeds: per_candidate keys files exactly as boms before 0.3 did; shared
  // adds "seeds = shared" to the hashed settings, so the two never mix.
  PolicyCache(std::string dir, const dynamics::CandidateSet& set, const data::Dataset& qlearning,
              std::shared_ptr<const rl::PolicyLearner> learner, std::uint64_t seed,
              rl::PolicySeeds seeds = rl::PolicySeeds::per_candidate);
  // The MOPO learner with these settings.
  PolicyCache(std::string dir, const dynamics::CandidateSet& set, const data::Dataset& qlearning,
              rl::MopoConfig cfg, std::uint64_t seed, rl::PolicySeeds seeds = rl::PolicySeeds::per_candidate);
  rl::PolicySeeds seeds() const { return seeds_; }
  // The seed candidate `i`'s policy is trained with (policy_seed of the run seed).
  std::uint64_t seed_of(int candidate) const;
  const rl::PolicyLearner& learner() const { return *learner_; }
  bool has(int candidate) const;
  // Loads the cached policy or trains it (MOPO on the candidate), then caches
  // it. If another process holds the candidate's claim (it is training that
  // policy), waits for it and loads its result instead of training twice.
  // The policy is the learner's: an actor network (MOPO, RAMBO) or a planner in the candidate's model.
  std::shared_ptr<rl::Policy> get_or_train(int candidate);
  std::string path(int candidate) const;
  // For several processes filling one cache: trains the candidate's policy
  // unless it is cached or another process holds its claim (an flock on
  // PATH.claim, released by the kernel if that process dies). Returns true
  // when this process trained it.
  bool train_unless_claimed(int candidate);
  // The same for several candidates at once: claims every one that is neither
  // cached nor claimed, trains those policies together as one StackedMopo
  // (each equal, to float tolerance, to its single training: same seeds), and
  // saves each. Returns the candidates this process trained. The batch's
  // training state is kept in batch_state_dir(those candidates) after every
  // epoch, so a batch interrupted by a crash or a kill resumes from its last
  // epoch; it is removed once every policy is saved.
  std::vector<int> train_batch_unless_claimed(const std::vector<int>& candidates);
  // DIR/batch-HASH.state, HASH of the learner's settings, the run seed and the candidates' hashes.
  std::string batch_state_dir(const std::vector<int>& candidates) const;
  int trained() const { return trained_; }  // policies trained by this process
  double train_seconds() const { return seconds_; }

 private:
  std::shared_ptr<rl::Policy> train(int candidate);  // learn + save; the caller holds the claim
  std::shared_ptr<rl::Policy> load(int candidate) const;
  void save(int candidate, const rl::LearnedPolicy& p) const;
  void require_trainable(int candidate) const;  // IoError for a missing policy the manifest names
  std::string dir_, cfg_hash_;
  const dynamics::CandidateSet& set_;
  const envs::TaskSpec* task_;  // the set's task, looked up once
  const data::Dataset& data_;
  std::shared_ptr<const rl::PolicyLearner> learner_;
  std::uint64_t seed_;
  rl::PolicySeeds seeds_;
  int trained_ = 0;
  double seconds_ = 0;
};

// A stable text of every MOPO setting, hashed (FNV-1a 64, hex): the cache key
// of MopoLearner's policies.
std::string mopo_config_hash(const rl::MopoConfig& c);

// The seed of a candidate's policy under run seed `seed`: a named core::Rng
// stream of the candidate's file hash, so the same candidate gets the same
// policy in any manifest, on any standard library.
std::uint64_t mopo_policy_seed(std::uint64_t seed, const std::string& candidate_hash);
// The seed of a candidate's policy under run seed `seed` and the seeds mode:
// per_candidate is mopo_policy_seed; shared is one stream ("policy-shared")
// of the run seed, the same for every candidate.
std::uint64_t policy_seed(std::uint64_t seed, const std::string& candidate_hash, rl::PolicySeeds mode);
// "shared" / "per-candidate" (the [policy] seeds values), and back (ConfigError naming `where`).
std::string policy_seeds_name(rl::PolicySeeds mode);
rl::PolicySeeds policy_seeds_from_name(const std::string& name, const std::string& where);

}  // namespace boms::loop
