#include "loop/rambo_candidates.hpp"

#include <filesystem>

#include "core/log.hpp"
#include "core/rng.hpp"
#include "dynamics/candidates.hpp"
#include "envs/vec_env.hpp"
#include "rl/policy.hpp"
#include "rl/rambo.hpp"

namespace boms::loop {

namespace fs = std::filesystem;

namespace {

// The fixed holdout sample (1,000 dataset transitions) the saved models' MSE is measured on.
struct Holdout {
  torch::Tensor obs, act, next_obs, reward;
  Holdout(const data::Dataset& q, std::uint64_t seed) {
    auto gen = nn::make_generator(core::Rng(seed).derive("rambo-holdout").seed());
    auto idx = torch::randint(q.size(), {std::min<std::int64_t>(1000, q.size())}, gen, torch::kLong);
    auto take = [&](const std::vector<float>& v, int w) {
      return torch::from_blob(const_cast<float*>(v.data()), {q.size(), w}, torch::kFloat).index_select(0, idx);
    };
    obs = take(q.observations, q.obs_dim);
    act = take(q.actions, q.act_dim);
    next_obs = take(q.next_observations, q.obs_dim);
    reward = take(q.rewards, 1);
  }
  double mse(dynamics::ProbabilisticEnsemble& m) const {
    torch::NoGradGuard ng;
    auto s = m->mean_step(obs, act);
    return torch::cat({s.next_obs - next_obs, s.reward - reward}, 1).pow(2).mean().item<double>();
  }
};

}  // namespace

dynamics::CandidateSet train_rambo_candidates(const dynamics::CandidateSet& set, int index, const data::Dataset& q,
                                              const rl::RamboConfig& cfg, const std::string& out, int save_every,
                                              int eval_every, int eval_episodes, std::uint64_t seed,
                                              const std::function<void(const RamboEpoch&)>& on_eval) {
  rl::Rambo rambo(set.task, q, dynamics::load_model(set, index), cfg, seed);
  fs::create_directories(out);
  dynamics::CandidateSet result;
  result.task = set.task;
  result.dataset = set.dataset;
  result.obs_dim = set.obs_dim;
  result.act_dim = set.act_dim;
  result.model = set.model;
  auto env = envs::Model::load(envs::task_spec(set.task));
  const Holdout holdout(q, seed);
  rambo.train([&](int epoch, const rl::MopoStats& st, const rl::RamboAdvStats& a) {
    if (epoch % save_every == 0 || epoch == cfg.policy.epochs) {
      char name[64], pol[64];
      std::snprintf(name, sizeof name, "epoch_%04d.pt", epoch);
      std::snprintf(pol, sizeof pol, "policy_%04d.pt", epoch);
      dynamics::Candidate c;
      c.seed = set.candidates[index].seed;
      c.epoch = epoch;
      c.holdout_mse = holdout.mse(rambo.model());
      c.file = name;
      c.policy = pol;
      dynamics::save_candidate(rambo.model(), (fs::path(out) / name).string(), c.seed, epoch, c.holdout_mse);
      rambo.sac().save_actor((fs::path(out) / pol).string(), {{"task", set.task}, {"rambo_epoch", std::to_string(epoch)}});
      c.hash = dynamics::file_hash((fs::path(out) / name).string());
      result.candidates.push_back(c);
      result.save((fs::path(out) / "manifest.json").string());
    }
    if (epoch % eval_every && epoch != cfg.policy.epochs) return;
    auto ev = envs::run_episodes(env, rl::actor_policy(rambo.sac().actor(), true), eval_episodes, 1000 + epoch);
    if (on_eval) on_eval({epoch, st.updates, ev.mean_return(), a});
  });
  spdlog::info("{} RAMBO candidates in {}/manifest.json", result.size(), out);
  return result;
}

}  // namespace boms::loop
