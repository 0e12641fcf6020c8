#include "campaign/rambo_candidates.hpp"

#include <filesystem>

#include "core/error.hpp"
#include "core/log.hpp"
#include "core/rng.hpp"
#include "dynamics/candidates.hpp"
#include "envs/vec_env.hpp"
#include "nn/device_tensor.hpp"
#include "rl/policy.hpp"
#include "rl/rambo.hpp"

namespace boms::campaign {

namespace fs = std::filesystem;

namespace {

// The fixed holdout sample (1,000 dataset transitions) the saved models' MSE is measured on.
struct Holdout {
  torch::Tensor obs, act, next_obs, reward;
  Holdout(const data::Dataset& q, std::uint64_t seed) {
    auto gen = nn::make_generator(core::Rng(seed).derive(core::streams::rambo_holdout).seed());
    auto idx = torch::randint(q.size(), {std::min<std::int64_t>(1000, q.size())}, gen, torch::kLong);
    auto take = [&](const std::vector<float>& v, int w) {
      return nn::to_device(
          torch::from_blob(const_cast<float*>(v.data()), {q.size(), w}, torch::kFloat).index_select(0, idx));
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

// A new set on the same task, dataset and model shape, with no candidates yet.
dynamics::CandidateSet without_candidates(const dynamics::CandidateSet& set) {
  dynamics::CandidateSet s;
  s.task = set.task;
  s.dataset = set.dataset;
  s.obs_dim = set.obs_dim;
  s.act_dim = set.act_dim;
  s.model = set.model;
  return s;
}

}  // namespace

dynamics::CandidateSet train_rambo_candidates(const dynamics::CandidateSet& set, int index,
                                              const data::Dataset& q, const rl::RamboConfig& cfg,
                                              const std::string& out, int save_every, int eval_every,
                                              int eval_episodes, std::uint64_t seed,
                                              const std::function<void(const RamboEpoch&)>& on_eval) {
  const auto& task = envs::task_spec(set.task);  // the manifest's task, looked up once
  rl::Rambo rambo(task, q, dynamics::load_model(set, index), cfg, seed);
  fs::create_directories(out);
  dynamics::CandidateSet result = without_candidates(set);
  auto env = envs::Model::load(task);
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
      rambo.sac().save_actor((fs::path(out) / pol).string(),
                             {{"task", set.task}, {"rambo_epoch", std::to_string(epoch)}});
      c.hash = dynamics::file_hash((fs::path(out) / name).string());
      result.candidates.push_back(c);
      result.save((fs::path(out) / "manifest.json").string());
    }
    if (epoch % eval_every && epoch != cfg.policy.epochs) return;
    auto ev = envs::run_episodes(env, rl::actor_policy(rambo.sac().actor(), true), eval_episodes,
                                 core::curve_episodes + epoch);
    if (on_eval) on_eval({epoch, st.updates, ev.mean_return(), a});
  });
  spdlog::info("{} RAMBO candidates in {}/manifest.json", result.size(), out);
  return result;
}

std::vector<int> rambo_saved_epochs(int epochs, int save_every) {
  require(epochs >= 1 && save_every >= 1, "RAMBO epochs and save_every", ">= 1 each",
          std::to_string(epochs) + " and " + std::to_string(save_every));
  std::vector<int> e;
  for (int k = 1; k <= epochs; ++k)
    if (k % save_every == 0 || k == epochs) e.push_back(k);  // train_rambo_candidates' rule
  return e;
}

dynamics::CandidateSet train_rambo_candidate_starts(
    const dynamics::CandidateSet& set, const std::vector<int>& indices, const data::Dataset& q,
    const rl::RamboConfig& cfg, const std::string& out, int save_every, int eval_every, int eval_episodes,
    std::uint64_t seed, const std::function<void(int, const RamboEpoch&)>& on_eval) {
  require(!indices.empty(), "RAMBO starts", "at least one starting candidate", "none");
  for (std::size_t k = 0; k < indices.size(); ++k) {
    require(indices[k] >= 0 && indices[k] < set.size(), "RAMBO start index",
            "in [0, " + std::to_string(set.size()) + ")", std::to_string(indices[k]));
    for (std::size_t m = 0; m < k; ++m)
      require(indices[m] != indices[k], "RAMBO start indices", "distinct",
              std::to_string(indices[k]) + " twice");
  }
  const std::vector<int> expected = rambo_saved_epochs(cfg.policy.epochs, save_every);
  fs::create_directories(out);
  dynamics::CandidateSet all = without_candidates(set);
  for (std::size_t k = 0; k < indices.size(); ++k) {
    const int index = indices[k];
    const std::string sub = "start-" + std::to_string(index);
    const std::string manifest = (fs::path(out) / sub / "manifest.json").string();
    dynamics::CandidateSet done;
    bool finished = false;
    if (fs::exists(manifest)) {
      done = dynamics::CandidateSet::load(manifest);
      std::vector<int> saved;
      for (const auto& c : done.candidates) saved.push_back(c.epoch);
      finished = saved == expected;  // cut short, or saved under other --epochs / --save-every: trained again
    }
    if (finished) {
      spdlog::info("RAMBO start {}: already trained ({} candidates)", index, done.size());
    } else {
      spdlog::info("RAMBO start {} ({} of {})", index, k + 1, indices.size());
      done = train_rambo_candidates(
          set, index, q, cfg, (fs::path(out) / sub).string(), save_every, eval_every, eval_episodes,
          core::stream_seed(seed, core::streams::rambo_start, static_cast<std::uint64_t>(index)),
          [&](const RamboEpoch& e) {
            if (on_eval) on_eval(index, e);
          });
    }
    for (auto c : done.candidates) {
      c.file = sub + "/" + c.file;
      c.policy = sub + "/" + c.policy;
      all.candidates.push_back(c);
    }
    all.save((fs::path(out) / "manifest.json").string());
  }
  spdlog::info("{} RAMBO candidates from {} starts in {}/manifest.json", all.size(), indices.size(), out);
  return all;
}

}  // namespace boms::campaign
