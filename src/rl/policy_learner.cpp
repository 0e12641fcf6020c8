#include "rl/policy_learner.hpp"

#include <sstream>

#include "core/error.hpp"
#include "core/log.hpp"
#include "core/progress.hpp"
#include "rl/stacked_mopo.hpp"

namespace boms::rl {

std::vector<LearnedPolicy> PolicyLearner::train_batch(const std::string& task, const data::Dataset& dataset,
                                                      std::vector<dynamics::ProbabilisticEnsemble> models,
                                                      const std::vector<std::uint64_t>& seeds,
                                                      const BatchTraining& how) const {
  std::vector<LearnedPolicy> out;
  core::Progress progress(how.label.empty() ? method() + " policies" : how.label, static_cast<int>(models.size()),
                          "policies");
  for (std::size_t k = 0; k < models.size(); ++k) {
    out.push_back(train(task, dataset, std::move(models[k]), seeds.at(k)));
    progress.advance();
  }
  progress.finish();
  return out;
}

namespace {

// Every MOPO setting as text; the defaults keep the cache keys of earlier versions.
std::string mopo_settings(const MopoConfig& c) {
  std::ostringstream s;
  s << c.epochs << ' ' << c.steps_per_epoch << ' ' << c.rollout_freq << ' ' << c.rollout_batch << ' ' << c.rollout_length
    << ' ' << c.penalty_coef << ' ' << c.real_ratio << ' ' << c.model_retain_epochs << ' ' << c.sac.gamma << ' '
    << c.sac.tau << ' ' << c.sac.actor_lr << ' ' << c.sac.critic_lr << ' ' << c.sac.alpha_lr << ' ' << c.sac.batch_size;
  for (int h : c.sac.hidden) s << " h" << h;
  // Non-default settings only, so the defaults keep earlier cache keys.
  if (c.penalty_kind != "aleatoric") s << " pk " << c.penalty_kind;
  if (c.sac.n_critics != 2) s << " nc " << c.sac.n_critics;
  if (c.sac.eta != 0) s << " eta " << c.sac.eta;
  return s.str();
}

}  // namespace

std::string MopoLearner::settings() const { return mopo_settings(cfg_); }

LearnedPolicy MopoLearner::train(const std::string& task, const data::Dataset& dataset,
                                 dynamics::ProbabilisticEnsemble model, std::uint64_t seed) const {
  Mopo mopo(task, dataset, std::move(model), cfg_, seed);
  mopo.train();
  return {mopo.sac().actor(), cfg_.sac.hidden, mopo.stats().mean_penalty};
}

std::vector<LearnedPolicy> MopoLearner::train_batch(const std::string& task, const data::Dataset& dataset,
                                                    std::vector<dynamics::ProbabilisticEnsemble> models,
                                                    const std::vector<std::uint64_t>& seeds,
                                                    const BatchTraining& how) const {
  if (models.size() == 1) return {train(task, dataset, std::move(models[0]), seeds.at(0))};
  const int n = static_cast<int>(seeds.size());
  StackedMopo mopo(task, dataset, std::move(models), cfg_, seeds);
  core::Progress progress(how.label.empty() ? "MOPO, " + std::to_string(n) + " policies stacked" : how.label,
                          cfg_.epochs, "epochs");
  if (const int done = StackedMopo::checkpoint_epoch(how.checkpoint_dir); done > 0) {
    spdlog::info("{} stacked MOPO policies: resuming after epoch {} of {} ({})", n, done, cfg_.epochs,
                 how.checkpoint_dir);
    progress.set(done);
  }
  mopo.train([&](int epoch, const std::vector<MopoStats>&) { progress.set(epoch); }, how.checkpoint_dir);
  progress.finish();
  std::vector<LearnedPolicy> out;
  for (std::size_t k = 0; k < seeds.size(); ++k) out.push_back({mopo.sac().actor(static_cast<int>(k)), cfg_.sac.hidden, 0});
  return out;
}

std::string RamboLearner::settings() const {
  std::ostringstream s;
  s << "rambo " << mopo_settings(cfg_.policy) << " bc " << cfg_.bc_epochs << ' ' << cfg_.bc_lr << ' ' << cfg_.bc_batch
    << " adv " << cfg_.adv_every << ' ' << cfg_.adv_steps << ' ' << cfg_.adv_batch << ' ' << cfg_.adv_lr << ' '
    << cfg_.adv_weight << ' ' << cfg_.logvar_coef;
  return s.str();
}

LearnedPolicy RamboLearner::train(const std::string& task, const data::Dataset& dataset,
                                  dynamics::ProbabilisticEnsemble model, std::uint64_t seed) const {
  Rambo rambo(task, dataset, std::move(model), cfg_, seed);
  rambo.train();
  return {rambo.sac().actor(), cfg_.policy.sac.hidden, 0};
}

std::vector<std::string> policy_learner_names() { return {"mopo", "rambo"}; }

std::unique_ptr<PolicyLearner> make_policy_learner(const std::string& method, const MopoConfig& mopo,
                                                   const RamboConfig& rambo) {
  if (method == "mopo") return std::make_unique<MopoLearner>(mopo);
  if (method == "rambo") return std::make_unique<RamboLearner>(rambo);
  throw ConfigError("policy.method", "one of mopo, rambo", "'" + method + "'");
}

}  // namespace boms::rl
