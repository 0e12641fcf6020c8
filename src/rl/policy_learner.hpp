// The seam between BOMS and an offline model-based RL method: given one
// candidate dynamics model, learn the policy BOMS evaluates and measures
// distances under. loop::PolicyCache trains through it and keys its files by
// the learner's settings; a profile chooses it with
//     [policy]
//     method = "mopo"     # or "rambo"
// A new method is one file in rl/ implementing PolicyLearner and one line in
// make_policy_learner (policy_learner.cpp).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "data/dataset.hpp"
#include "dynamics/probabilistic_ensemble.hpp"
#include "nn/layers.hpp"
#include "rl/mopo.hpp"
#include "rl/rambo.hpp"

namespace boms::rl {

struct LearnedPolicy {
  nn::TanhGaussianActor actor{nullptr};
  std::vector<int> hidden;  // the actor's hidden sizes (for saving it)
  double mean_penalty = 0;  // MOPO's last-epoch mean penalty (0 where the method has none)
};

// How a batch is trained: checkpoint_dir non-empty keeps the whole batch's
// training state there after every epoch, so an interrupted batch resumes
// from its last epoch (a learner that cannot checkpoint ignores it); label
// names the batch's progress line.
struct BatchTraining {
  std::string checkpoint_dir;
  std::string label;
};

class PolicyLearner {
 public:
  virtual ~PolicyLearner() = default;
  virtual std::string method() const = 0;
  // A stable text of every setting that changes the policy (hashed into cache keys).
  virtual std::string settings() const = 0;
  // dataset: the Q-learning view (timeouts dropped).
  virtual LearnedPolicy train(const std::string& task, const data::Dataset& dataset,
                              dynamics::ProbabilisticEnsemble model, std::uint64_t seed) const = 0;
  // Several candidates' policies; the default trains them one by one. Each
  // equals (to float tolerance) its single training with the same seed.
  virtual std::vector<LearnedPolicy> train_batch(const std::string& task, const data::Dataset& dataset,
                                                 std::vector<dynamics::ProbabilisticEnsemble> models,
                                                 const std::vector<std::uint64_t>& seeds,
                                                 const BatchTraining& how = {}) const;
};

// MOPO (penalized rollouts, SAC); batches are trained as one StackedMopo.
class MopoLearner : public PolicyLearner {
 public:
  explicit MopoLearner(MopoConfig cfg) : cfg_(std::move(cfg)) {}
  std::string method() const override { return "mopo"; }
  std::string settings() const override;
  LearnedPolicy train(const std::string& task, const data::Dataset& dataset, dynamics::ProbabilisticEnsemble model,
                      std::uint64_t seed) const override;
  // Stacked, with a progress line per epoch; resumes from how.checkpoint_dir.
  std::vector<LearnedPolicy> train_batch(const std::string& task, const data::Dataset& dataset,
                                         std::vector<dynamics::ProbabilisticEnsemble> models,
                                         const std::vector<std::uint64_t>& seeds,
                                         const BatchTraining& how = {}) const override;
  const MopoConfig& config() const { return cfg_; }

 private:
  MopoConfig cfg_;
};

// RAMBO from the candidate model (adversarial model updates during SAC); the
// policy at the end is the candidate's. One at a time.
class RamboLearner : public PolicyLearner {
 public:
  explicit RamboLearner(RamboConfig cfg) : cfg_(std::move(cfg)) {}
  std::string method() const override { return "rambo"; }
  std::string settings() const override;
  LearnedPolicy train(const std::string& task, const data::Dataset& dataset, dynamics::ProbabilisticEnsemble model,
                      std::uint64_t seed) const override;

 private:
  RamboConfig cfg_;
};

std::vector<std::string> policy_learner_names();  // "mopo", "rambo"
// The learner of `method` with these settings; an unknown method is a ConfigError listing the known ones.
std::unique_ptr<PolicyLearner> make_policy_learner(const std::string& method, const MopoConfig& mopo,
                                                   const RamboConfig& rambo);

}  // namespace boms::rl
