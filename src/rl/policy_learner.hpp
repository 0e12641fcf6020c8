// The seam between BOMS and an offline model-based RL method: given one
// candidate dynamics model, learn the policy BOMS evaluates and measures
// distances under. loop::PolicyCache trains through it and keys its files by
// the learner's settings; a profile chooses it with
//     [policy]
//     method = "mopo"     # or "rambo", "planner", "finetune"
// A new method is one file in rl/ implementing PolicyLearner and one line in
// make_policy_learner (policy_learner.cpp).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "data/dataset.hpp"
#include "dynamics/probabilistic_ensemble.hpp"
#include "envs/task.hpp"
#include "nn/layers.hpp"
#include "rl/finetune.hpp"
#include "rl/mopo.hpp"
#include "rl/planner.hpp"
#include "rl/policy.hpp"
#include "rl/rambo.hpp"

namespace boms::rl {

struct LearnedPolicy {
  PolicyPtr policy;                      // what is evaluated (every learner sets it)
  nn::TanhGaussianActor actor{nullptr};  // network learners: the actor (policy wraps it)
  std::vector<int> hidden;               // the actor's hidden sizes (for saving it)
  double mean_penalty = 0;               // MOPO's last-epoch mean penalty (0 where the method has none)
  std::string artifact;  // a set-level file it uses (a planner's prior), in the cache's folder
};
// A network learner's result: policy = the actor as an rl::ActorPolicy.
LearnedPolicy learned_actor(nn::TanhGaussianActor actor, std::vector<int> hidden, double mean_penalty = 0);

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
  virtual LearnedPolicy train(const envs::TaskSpec& task, const data::Dataset& dataset,
                              dynamics::ProbabilisticEnsemble model, std::uint64_t seed) const = 0;
  // Several candidates' policies; the default trains them one by one. Each
  // equals (to float tolerance) its single training with the same seed.
  virtual std::vector<LearnedPolicy> train_batch(const envs::TaskSpec& task, const data::Dataset& dataset,
                                                 std::vector<dynamics::ProbabilisticEnsemble> models,
                                                 const std::vector<std::uint64_t>& seeds,
                                                 const BatchTraining& how = {}) const;
  // Policy files. The default is an actor file (Sac::save_actor's format,
  // meta added to its metadata); `model` is called only by learners whose
  // policy needs the candidate's model (a planner).
  virtual std::string file_suffix() const { return ".pt"; }
  virtual void save(const LearnedPolicy& p, const std::string& path, int obs_dim, int act_dim,
                    const std::map<std::string, std::string>& meta) const;
  virtual PolicyPtr load(const std::string& path, const envs::TaskSpec& task, int obs_dim, int act_dim,
                         const std::function<dynamics::ProbabilisticEnsemble()>& model) const;
  // Where a learner keeps what it trains once per candidate set (a planner's
  // prior): the policy cache's folder. The default keeps nothing.
  virtual void use_folder(const std::string& dir) const {}
};

// MOPO (penalized rollouts, SAC); batches are trained as one StackedMopo.
class MopoLearner : public PolicyLearner {
 public:
  explicit MopoLearner(MopoConfig cfg) : cfg_(std::move(cfg)) {}
  std::string method() const override { return "mopo"; }
  std::string settings() const override;
  LearnedPolicy train(const envs::TaskSpec& task, const data::Dataset& dataset,
                      dynamics::ProbabilisticEnsemble model, std::uint64_t seed) const override;
  // Stacked, with a progress line per epoch; resumes from how.checkpoint_dir.
  std::vector<LearnedPolicy> train_batch(const envs::TaskSpec& task, const data::Dataset& dataset,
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
  LearnedPolicy train(const envs::TaskSpec& task, const data::Dataset& dataset,
                      dynamics::ProbabilisticEnsemble model, std::uint64_t seed) const override;

 private:
  RamboConfig cfg_;
};

// The candidate's policy is a planner in its model (rl/planner.hpp): the
// prior and value are trained once per dataset and kept in the cache's
// folder (planner-prior-HASH.pt, trained under a claim, so concurrent
// workers train it once); per candidate there is nothing to train, and the
// policy file (.planner.json) records the settings, the prior and the noise seed.
class PlannerLearner : public PolicyLearner {
 public:
  explicit PlannerLearner(PlannerConfig cfg) : cfg_(std::move(cfg)) {}
  std::string method() const override { return "planner"; }
  std::string settings() const override { return planner_settings(cfg_); }
  LearnedPolicy train(const envs::TaskSpec& task, const data::Dataset& dataset,
                      dynamics::ProbabilisticEnsemble model, std::uint64_t seed) const override;
  std::string file_suffix() const override { return ".planner.json"; }
  void save(const LearnedPolicy& p, const std::string& path, int obs_dim, int act_dim,
            const std::map<std::string, std::string>& meta) const override;
  PolicyPtr load(const std::string& path, const envs::TaskSpec& task, int obs_dim, int act_dim,
                 const std::function<dynamics::ProbabilisticEnsemble()>& model) const override;
  void use_folder(const std::string& dir) const override;
  // The prior for this dataset: loaded from the folder, or trained (and saved there).
  PlannerPrior prior_for(const data::Dataset& dataset) const;
  const PlannerConfig& config() const { return cfg_; }

 private:
  std::string prior_file(const data::Dataset& dataset) const;  // "planner-prior-HASH.pt"
  PlannerConfig cfg_;
  mutable std::mutex mu_;
  mutable std::string folder_;
  mutable std::map<std::string, PlannerPrior> priors_;  // by file name
};

// A candidate's policy is the set's base policy (rl/finetune.hpp) fine-tuned
// for U updates of penalized SAC in the candidate's model. The base is trained
// once per dataset and settings, kept in the cache's folder as
// finetune-base-HASH/ (a SAC checkpoint, written under a claim and renamed
// into place, so concurrent workers train it once and a crash leaves none
// half-written); per candidate only the fine-tune runs. Policy files are
// actor files.
class FinetuneLearner : public PolicyLearner {
 public:
  explicit FinetuneLearner(FinetuneConfig cfg);
  std::string method() const override { return "finetune"; }
  std::string settings() const override { return finetune_settings(cfg_); }
  LearnedPolicy train(const envs::TaskSpec& task, const data::Dataset& dataset,
                      dynamics::ProbabilisticEnsemble model, std::uint64_t seed) const override;
  void use_folder(const std::string& dir) const override;
  // The base's checkpoint folder for this dataset: found in the folder, or trained (and saved there).
  std::string base_for(const data::Dataset& dataset) const;
  const FinetuneConfig& config() const { return cfg_; }

 private:
  std::string base_name(const data::Dataset& dataset) const;  // "finetune-base-HASH"
  FinetuneConfig cfg_;
  mutable std::mutex mu_;
  mutable std::string folder_;
  mutable std::map<std::string, std::string> bases_;  // name -> checkpoint folder (found or trained)
};

// A content hash of a dataset's arrays (16 hex digits): the key of the
// artifacts trained once per candidate set (a planner's prior, a fine-tune's base).
std::string dataset_key(const data::Dataset& d);

std::vector<std::string> policy_learner_names();  // "mopo", "rambo", "planner", "finetune"
// The learner of `method` with these settings; an unknown method is a ConfigError listing the known ones.
std::unique_ptr<PolicyLearner> make_policy_learner(const std::string& method, const MopoConfig& mopo,
                                                   const RamboConfig& rambo,
                                                   const PlannerConfig& planner = {},
                                                   const FinetuneConfig& finetune = {});

}  // namespace boms::rl
