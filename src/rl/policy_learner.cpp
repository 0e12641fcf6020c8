#include "rl/policy_learner.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/claim.hpp"
#include "core/error.hpp"
#include "core/files.hpp"
#include "core/hash.hpp"
#include "core/log.hpp"
#include "core/progress.hpp"
#include "core/rng.hpp"
#include "rl/actor_file.hpp"
#include "rl/sac.hpp"
#include "rl/stacked_mopo.hpp"

namespace boms::rl {

LearnedPolicy learned_actor(nn::TanhGaussianActor actor, std::vector<int> hidden, double mean_penalty) {
  LearnedPolicy p;
  p.policy = make_actor_policy(actor);
  p.actor = std::move(actor);
  p.hidden = std::move(hidden);
  p.mean_penalty = mean_penalty;
  return p;
}

void PolicyLearner::save(const LearnedPolicy& p, const std::string& path, int od, int ad,
                         const std::map<std::string, std::string>& meta) const {
  require(!p.actor.is_empty(), "saving a " + method() + " policy", "an actor network", "none");
  save_actor_module(p.actor, od, ad, p.hidden, path, meta);
}

PolicyPtr PolicyLearner::load(const std::string& path, const envs::TaskSpec&, int od, int ad,
                              const std::function<dynamics::ProbabilisticEnsemble()>&) const {
  return make_actor_policy(load_actor_file(path, od, ad));
}

std::vector<LearnedPolicy> PolicyLearner::train_batch(const envs::TaskSpec& task,
                                                      const data::Dataset& dataset,
                                                      std::vector<dynamics::ProbabilisticEnsemble> models,
                                                      const std::vector<std::uint64_t>& seeds,
                                                      const BatchTraining& how) const {
  std::vector<LearnedPolicy> out;
  core::Progress progress(how.label.empty() ? method() + " policies" : how.label,
                          static_cast<int>(models.size()), "policies");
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
  s << c.epochs << ' ' << c.steps_per_epoch << ' ' << c.rollout_freq << ' ' << c.rollout_batch << ' '
    << c.rollout_length << ' ' << c.penalty_coef << ' ' << c.real_ratio << ' ' << c.model_retain_epochs << ' '
    << c.sac.gamma << ' ' << c.sac.tau << ' ' << c.sac.actor_lr << ' ' << c.sac.critic_lr << ' '
    << c.sac.alpha_lr << ' ' << c.sac.batch_size;
  for (int h : c.sac.hidden) s << " h" << h;
  // Non-default settings only, so the defaults keep earlier cache keys.
  if (c.penalty_kind != "aleatoric") s << " pk " << c.penalty_kind;
  if (c.sac.n_critics != 2) s << " nc " << c.sac.n_critics;
  if (c.sac.eta != 0) s << " eta " << c.sac.eta;
  return s.str();
}

}  // namespace

std::string MopoLearner::settings() const { return mopo_settings(cfg_); }

LearnedPolicy MopoLearner::train(const envs::TaskSpec& task, const data::Dataset& dataset,
                                 dynamics::ProbabilisticEnsemble model, std::uint64_t seed) const {
  Mopo mopo(task, dataset, std::move(model), cfg_, seed);
  mopo.train();
  return learned_actor(mopo.sac().actor(), cfg_.sac.hidden, mopo.stats().mean_penalty);
}

std::vector<LearnedPolicy> MopoLearner::train_batch(const envs::TaskSpec& task, const data::Dataset& dataset,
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
  for (std::size_t k = 0; k < seeds.size(); ++k)
    out.push_back(learned_actor(mopo.sac().actor(static_cast<int>(k)), cfg_.sac.hidden));
  return out;
}

std::string RamboLearner::settings() const {
  std::ostringstream s;
  s << "rambo " << mopo_settings(cfg_.policy) << " bc " << cfg_.bc_epochs << ' ' << cfg_.bc_lr << ' '
    << cfg_.bc_batch << " adv " << cfg_.adv_every << ' ' << cfg_.adv_steps << ' ' << cfg_.adv_batch << ' '
    << cfg_.adv_lr << ' ' << cfg_.adv_weight << ' ' << cfg_.logvar_coef;
  return s.str();
}

LearnedPolicy RamboLearner::train(const envs::TaskSpec& task, const data::Dataset& dataset,
                                  dynamics::ProbabilisticEnsemble model, std::uint64_t seed) const {
  Rambo rambo(task, dataset, std::move(model), cfg_, seed);
  rambo.train();
  return learned_actor(rambo.sac().actor(), cfg_.policy.sac.hidden);
}

// ------------------------------------------------------------ PlannerLearner

namespace {
// The prior does not depend on the run seed: a planner's seed touches only its noise.
}  // namespace

std::string dataset_key(const data::Dataset& d) {
  core::Fnv1a h;
  h.add(d.observations.data(), d.observations.size() * sizeof(float));
  h.add(d.actions.data(), d.actions.size() * sizeof(float));
  h.add(d.rewards.data(), d.rewards.size() * sizeof(float));
  h.add(d.next_observations.data(), d.next_observations.size() * sizeof(float));
  h.add(d.terminals.data(), d.terminals.size());
  return core::hex16(h.value());
}

void PlannerLearner::use_folder(const std::string& dir) const {
  std::lock_guard<std::mutex> lock(mu_);
  folder_ = dir;
}

std::string PlannerLearner::prior_file(const data::Dataset& d) const {
  std::string text = "prior " + std::to_string(d.obs_dim) + "/" + std::to_string(d.act_dim);
  for (int h : cfg_.hidden) text += " h" + std::to_string(h);
  text += " u" + std::to_string(cfg_.prior_updates) + " b" + std::to_string(cfg_.prior_batch) + " lr" +
          std::to_string(cfg_.prior_lr) + " vh" + std::to_string(cfg_.value_horizon) + " g" +
          std::to_string(cfg_.value_gamma) + " data " + dataset_key(d);
  if (cfg_.prior_top < 1) text += " top" + std::to_string(cfg_.prior_top);  // earlier priors keep their names
  return "planner-prior-" + core::hex16(core::fnv1a(text)) + ".pt";
}

PlannerPrior PlannerLearner::prior_for(const data::Dataset& d) const {
  const std::string name = prior_file(d);
  std::lock_guard<std::mutex> lock(mu_);
  if (auto it = priors_.find(name); it != priors_.end()) return it->second;
  auto train_it = [&] {
    PlannerPriorReport rep;
    auto p = train_planner_prior(d, cfg_, core::stream_seed(0, core::streams::planner_prior), &rep);
    spdlog::info(
        "planner prior trained on {} rows (its BC on {}; {} updates): BC loss {:.4f}, value loss {:.4f} "
        "(scale {:.1f})",
        rep.rows, rep.bc_rows, cfg_.prior_updates, rep.bc_loss, rep.value_loss, rep.value_scale);
    return p;
  };
  PlannerPrior p{nullptr};
  if (folder_.empty()) {
    p = train_it();
  } else {
    const std::string path = folder_ + "/" + name;
    std::filesystem::create_directories(folder_);
    if (!std::filesystem::exists(path)) {
      core::FileClaim claim(path + ".claim", /*wait=*/true);  // another worker may be training it
      if (!std::filesystem::exists(path)) {
        p = train_it();
        save_planner_prior(p, path, settings());
      }
    }
    if (p.is_empty()) p = load_planner_prior(path, d.obs_dim, d.act_dim);
  }
  priors_.emplace(name, p);
  return p;
}

LearnedPolicy PlannerLearner::train(const envs::TaskSpec& task, const data::Dataset& dataset,
                                    dynamics::ProbabilisticEnsemble model, std::uint64_t seed) const {
  LearnedPolicy p;
  p.policy = std::make_shared<MppiPlanner>(task, std::move(model), prior_for(dataset), cfg_, seed);
  p.hidden = cfg_.hidden;
  p.artifact = prior_file(dataset);
  return p;
}

void PlannerLearner::save(const LearnedPolicy& p, const std::string& path, int od, int ad,
                          const std::map<std::string, std::string>& meta) const {
  auto* planner = dynamic_cast<const MppiPlanner*>(p.policy.get());
  require(planner != nullptr, "saving a planner policy", "an rl::MppiPlanner",
          p.policy ? p.policy->kind() : "none");
  const std::string prior = p.artifact;
  require(!prior.empty(), "saving a planner policy", "the name of its prior file", "none");
  {
    std::lock_guard<std::mutex> lock(mu_);
    require(!folder_.empty(), "saving a planner policy", "a folder for its prior (use_folder)", "none");
  }
  nlohmann::json j = {{"format", "boms-planner/1"},
                      {"settings", settings()},
                      {"prior", prior},
                      {"seed", std::to_string(planner->seed())},
                      {"obs_dim", od},
                      {"act_dim", ad}};
  for (const auto& [k, v] : meta) j["meta"][k] = v;
  core::write_file_atomic(path, j.dump(1) + "\n");
}

PolicyPtr PlannerLearner::load(const std::string& path, const envs::TaskSpec& task, int od, int ad,
                               const std::function<dynamics::ProbabilisticEnsemble()>& model) const {
  std::string prior_name, seed_text, their_settings;
  try {
    std::ifstream in(path);
    const nlohmann::json j = nlohmann::json::parse(in);
    if (!j.is_object() || j.value("format", "") != "boms-planner/1")
      throw InputError(path, "a planner policy file (format boms-planner/1)", j.dump().substr(0, 80));
    prior_name = j.at("prior").get<std::string>();
    seed_text = j.at("seed").get<std::string>();
    their_settings = j.value("settings", "");
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, "a boms-planner/1 JSON file with prior, seed and settings as text", e.what());
  }
  if (their_settings != settings())
    throw InputError(path, "a planner of these settings (" + settings() + ")", "'" + their_settings + "'");
  std::uint64_t seed = 0;
  std::size_t used = 0;
  try {
    seed = std::stoull(seed_text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != seed_text.size() || seed_text[0] == '-')
    throw InputError(path + ": seed", "an unsigned integer as text", "'" + seed_text + "'");
  // The prior: the one this process holds, else the file beside the policy (then held for the next load).
  PlannerPrior prior{nullptr};
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (auto it = priors_.find(prior_name); it != priors_.end()) {
      prior = it->second;
    } else {
      prior = load_planner_prior((std::filesystem::path(path).parent_path() / prior_name).string(), od, ad);
      priors_.emplace(prior_name, prior);
    }
  }
  return std::make_shared<MppiPlanner>(task, model(), prior, cfg_, seed);
}

// ------------------------------------------------------------ FinetuneLearner

namespace {
// The base does not depend on the run seed: a fine-tune's seed touches only the fine-tune.
}  // namespace

FinetuneLearner::FinetuneLearner(FinetuneConfig cfg) : cfg_(std::move(cfg)) { check_finetune_config(cfg_); }

void FinetuneLearner::use_folder(const std::string& dir) const {
  std::lock_guard<std::mutex> lock(mu_);
  folder_ = dir;
}

std::string FinetuneLearner::base_name(const data::Dataset& d) const {
  const std::string text = finetune_base_settings(cfg_) + " dims " + std::to_string(d.obs_dim) + "/" +
                           std::to_string(d.act_dim) + " data " + dataset_key(d);
  return "finetune-base-" + core::hex16(core::fnv1a(text));
}

std::string FinetuneLearner::base_for(const data::Dataset& d) const {
  namespace fs = std::filesystem;
  const std::string name = base_name(d);
  std::lock_guard<std::mutex> lock(mu_);
  if (auto it = bases_.find(name); it != bases_.end()) return it->second;
  const fs::path dir = folder_.empty()
                           ? fs::temp_directory_path() / ("boms-" + name + "-" + std::to_string(::getpid()))
                           : fs::path(folder_) / name;
  if (!fs::exists(dir / "sac_state.pt")) {
    fs::create_directories(dir.parent_path());
    core::FileClaim claim(dir.string() + ".claim", /*wait=*/true);  // another worker may be training it
    if (!fs::exists(dir / "sac_state.pt")) {
      FinetuneBaseReport rep;
      Sac base = train_finetune_base(d, cfg_, core::stream_seed(0, core::streams::finetune_base), &rep);
      spdlog::info(
          "finetune base ({}) on {} rows: BC loss {:.4f}, {} base updates, critic loss {:.4f}, Q {:.1f}, "
          "alpha {:.3f}",
          cfg_.base, rep.rows, rep.bc_loss, cfg_.base_updates, rep.critic_loss, rep.q_mean, rep.alpha);
      const fs::path tmp = dir.string() + ".tmp";
      fs::remove_all(tmp);
      base.save_checkpoint(tmp.string());
      core::commit_folder(tmp.string(), dir.string());
    }
  }
  bases_.emplace(name, dir.string());
  return dir.string();
}

LearnedPolicy FinetuneLearner::train(const envs::TaskSpec& task, const data::Dataset& dataset,
                                     dynamics::ProbabilisticEnsemble model, std::uint64_t seed) const {
  const std::string base = base_for(dataset);
  MopoStats st;
  Sac sac = finetune_from_base(task, dataset, std::move(model), cfg_, base, seed, &st);
  LearnedPolicy p = learned_actor(sac.actor(), cfg_.tune.sac.hidden, st.mean_penalty);
  p.artifact = std::filesystem::path(base).filename().string();
  return p;
}

std::vector<std::string> policy_learner_names() { return {"mopo", "rambo", "planner", "finetune"}; }

std::unique_ptr<PolicyLearner> make_policy_learner(const std::string& method, const MopoConfig& mopo,
                                                   const RamboConfig& rambo, const PlannerConfig& planner,
                                                   const FinetuneConfig& finetune) {
  if (method == "mopo") return std::make_unique<MopoLearner>(mopo);
  if (method == "rambo") return std::make_unique<RamboLearner>(rambo);
  if (method == "planner") return std::make_unique<PlannerLearner>(planner);
  if (method == "finetune") return std::make_unique<FinetuneLearner>(finetune);
  throw ConfigError("policy.method", "one of mopo, rambo, planner, finetune", "'" + method + "'");
}

}  // namespace boms::rl
