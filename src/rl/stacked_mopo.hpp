// MOPO for P candidates at once: policy p learns on model p, with its own
// rollouts, model buffer and random stream, while the P SAC updates run as
// one StackedSac update. Policy p equals Mopo(task, dataset, models[p], cfg,
// seeds[p]) to float tolerance (tests/test_mopo_fqe.cpp, StackedMopo.*): the
// batching changes the cost, not the learner.
//
// Rollouts stay per policy: each is already a few large matmuls (rollout_batch
// rows through a K-member ensemble), so stacking them would save little, and
// per-policy termination gives ragged batches.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "envs/task.hpp"
#include "rl/mopo.hpp"
#include "rl/stacked_sac.hpp"

namespace boms::rl {

class StackedMopo {
 public:
  // dataset: the qlearning view (timeouts dropped); one model and one seed per policy.
  StackedMopo(const envs::TaskSpec& task, const data::Dataset& dataset,
              std::vector<dynamics::ProbabilisticEnsemble> models, MopoConfig cfg,
              const std::vector<std::uint64_t>& seeds);
  int size() const { return sac_.size(); }
  // Runs all epochs; on_epoch(epoch, stats per policy) after each.
  // on_epoch(epoch, stats) after each epoch. checkpoint_dir non-empty: the
  // whole state is saved there (atomically) every checkpoint_every epochs and
  // at the end, after on_epoch; a dir that holds a checkpoint resumes from it,
  // and the run continues exactly as an uninterrupted one would.
  void train(const std::function<void(int, const std::vector<MopoStats>&)>& on_epoch = {},
             const std::string& checkpoint_dir = "", int checkpoint_every = 1);
  // The epoch a checkpoint in `dir` ends with (0: none).
  static int checkpoint_epoch(const std::string& dir);
  StackedSac& sac() { return sac_; }
  const std::vector<MopoStats>& stats() const { return stats_; }

 private:
  const envs::TaskSpec* task_;
  MopoConfig cfg_;
  std::vector<dynamics::ProbabilisticEnsemble> models_;
  StackedSac sac_;
  ReplayBuffer real_;
  std::vector<ReplayBuffer> fake_;
  std::vector<MopoStats> stats_;
};

}  // namespace boms::rl
