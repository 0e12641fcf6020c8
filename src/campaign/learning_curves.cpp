#include "campaign/learning_curves.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "core/log.hpp"
#include "core/progress.hpp"
#include "core/rng.hpp"
#include "data/d4rl_hdf5.hpp"
#include "dynamics/candidates.hpp"
#include "envs/vec_env.hpp"
#include "loop/policy_cache.hpp"
#include "loop/profile.hpp"
#include "rl/mopo.hpp"
#include "rl/policy.hpp"
#include "rl/stacked_mopo.hpp"

namespace boms::campaign {

std::string curve_actor_name(int candidate, std::uint64_t seed) {
  return "candidate_" + std::to_string(candidate) + "_seed_" + std::to_string(seed) + ".pt";
}

namespace {

struct CurveInputs {
  dynamics::CandidateSet set;
  data::Dataset q;
  rl::MopoConfig cfg;
  rl::PolicySeeds seeds = rl::PolicySeeds::shared;
};

CurveInputs load_curve_inputs(const CurveOptions& o) {
  CurveInputs in;
  in.set = dynamics::CandidateSet::load(o.manifest);
  auto raw = data::read_d4rl(o.dataset);
  data::check_dims(raw, in.set.obs_dim, in.set.act_dim, o.dataset, in.set.task);
  in.q = data::qlearning_view(raw);
  const auto profile = loop::load_profile(o.profile);
  in.cfg = loop::mopo_for(profile, envs::task_spec(in.set.task), o.kind);
  in.seeds = profile.policy_seeds;
  if (o.epochs > 0) in.cfg.epochs = o.epochs;
  return in;
}

CurveRow curve_row(const envs::EpisodeStats& ev, const rl::MopoStats& st, int candidate, std::uint64_t seed,
                   int epoch, double secs) {
  CurveRow r;
  r.candidate = candidate;
  r.seed = seed;
  r.epoch = epoch;
  r.updates = st.updates;
  r.mean_return = ev.mean_return();
  double ss = 0, len = 0;
  for (double x : ev.returns) ss += (x - r.mean_return) * (x - r.mean_return);
  for (int l : ev.lengths) len += l;
  r.std_return = ev.returns.size() > 1 ? std::sqrt(ss / (ev.returns.size() - 1)) : 0.0;
  r.mean_length = len / ev.lengths.size();
  r.penalty = st.mean_penalty;
  r.model_reward = st.mean_model_reward;
  r.survival = st.rollout_survival;
  r.q_mean = st.q_mean;
  r.q_std = st.q_std;
  r.alpha = st.alpha;
  r.seconds = secs;
  return r;
}

}  // namespace

std::vector<CurveRow> mopo_train_curve(const CurveOptions& o, int index, std::uint64_t seed,
                                       const std::string& out,
                                       const std::function<void(const CurveRow&)>& on_row) {
  auto in = load_curve_inputs(o);
  require(index >= 0 && index < in.set.size(), o.manifest + ": --index",
          "in [0, " + std::to_string(in.set.size()) + ")", std::to_string(index));
  const auto& task = envs::task_spec(in.set.task);
  rl::Mopo mopo(task, in.q, dynamics::load_model(in.set, index), in.cfg, seed);
  auto env = envs::Model::load(task);
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<CurveRow> rows;
  mopo.train([&](int epoch, const rl::MopoStats& st) {
    if (epoch % o.eval_every && epoch != in.cfg.epochs) return;
    auto ev = envs::run_episodes(env, rl::actor_policy(mopo.sac().actor(), true), o.eval_episodes,
                                 core::curve_episodes + epoch);
    rows.push_back(curve_row(ev, st, index, seed, epoch, core::seconds_since(t0)));
    if (on_row) on_row(rows.back());
  });
  if (!out.empty()) mopo.sac().save_actor(out, {{"task", in.set.task}});
  return rows;
}

std::vector<CurveRow> mopo_learning_curves(const CurveOptions& o,
                                           const std::function<void(const CurveRow&)>& on_row) {
  require(!o.candidates.empty() && !o.seeds.empty(), "mopo curves", "at least one candidate and one seed",
          std::to_string(o.candidates.size()) + " candidates, " + std::to_string(o.seeds.size()) + " seeds");
  auto in = load_curve_inputs(o);
  const auto& set = in.set;
  const auto& q = in.q;
  const auto& cfg = in.cfg;

  struct Pair {
    int candidate;
    std::uint64_t seed;
  };
  std::vector<Pair> pairs;
  std::vector<dynamics::ProbabilisticEnsemble> models;
  std::vector<std::uint64_t> sac_seeds;
  for (int c : o.candidates) {
    require(c >= 0 && c < set.size(), o.manifest + ": candidate",
            "in [0, " + std::to_string(set.size()) + ")", std::to_string(c));
    auto model = dynamics::load_model(set, c);
    for (auto s : o.seeds) {
      pairs.push_back({c, s});
      models.push_back(model);  // shared read-only: rollouts never change the model
      sac_seeds.push_back(
          loop::policy_seed(s, set.candidates[c].hash, in.seeds));  // = the policy cache's with run seed s
    }
  }
  if (!o.save_dir.empty()) std::filesystem::create_directories(o.save_dir);
  spdlog::info(
      "mopo curves: {} policies ({} candidates x {} seeds), {} x {} updates, h = {}, lambda = {}, {} critics",
      pairs.size(), o.candidates.size(), o.seeds.size(), cfg.epochs, cfg.steps_per_epoch, cfg.rollout_length,
      cfg.penalty_coef, cfg.sac.n_critics);
  const auto& task = envs::task_spec(set.task);
  rl::StackedMopo mopo(task, q, models, cfg, sac_seeds);
  auto env = envs::Model::load(task);
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<CurveRow> rows;
  if (const int e = rl::StackedMopo::checkpoint_epoch(o.state_dir); e > 0)
    spdlog::info("mopo curves: resuming after epoch {} from {}", e, o.state_dir);
  mopo.train(
      [&](int epoch, const std::vector<rl::MopoStats>& st) {
        if (epoch % o.eval_every && epoch != cfg.epochs) return;
        const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        for (std::size_t p = 0; p < pairs.size(); ++p) {
          auto ev = envs::run_episodes(env, rl::actor_policy(mopo.sac().actor(static_cast<int>(p)), true),
                                       o.eval_episodes, core::curve_episodes + epoch);
          CurveRow r = curve_row(ev, st[p], pairs[p].candidate, pairs[p].seed, epoch, secs);
          rows.push_back(r);
          if (on_row) on_row(r);
        }
      },
      o.state_dir, o.eval_every);
  if (!o.save_dir.empty())
    for (std::size_t p = 0; p < pairs.size(); ++p)
      mopo.sac().save_actor(
          static_cast<int>(p),
          (std::filesystem::path(o.save_dir) / curve_actor_name(pairs[p].candidate, pairs[p].seed)).string(),
          {{"task", set.task}, {"candidate", std::to_string(pairs[p].candidate)}});
  return rows;
}

int curve_checkpoint_epoch(const std::string& state_dir) {
  return rl::StackedMopo::checkpoint_epoch(state_dir);
}

std::vector<std::string> curve_rows_upto(const std::string& csv, int upto) {
  std::vector<std::string> rows;
  std::ifstream in(csv);
  std::string line;
  bool header = true;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (header) {  // the first line is the header
      header = false;
      continue;
    }
    // candidate,seed,epoch,...
    const auto a = line.find(','), b = a == std::string::npos ? a : line.find(',', a + 1);
    const auto c = b == std::string::npos ? b : line.find(',', b + 1);
    const std::string field = c == std::string::npos ? "" : line.substr(b + 1, c - b - 1);
    char* end = nullptr;
    const long epoch = std::strtol(field.c_str(), &end, 10);
    if (field.empty() || *end != '\0') {
      std::string found = "'";  // built in steps: GCC 12 warns falsely on "'" + substr + "'" here
      found.append(line, 0, 60);
      found += "'";
      throw InputError(csv + ":" + std::to_string(lineno),
                       "a curve row 'candidate,seed,epoch,...' (resuming "
                       "from its checkpoint keeps the rows up to it)",
                       found);
    }
    if (epoch <= upto) rows.push_back(line);
  }
  return rows;
}

std::string curve_csv_header() {
  return "candidate,seed,epoch,updates,mean_return,std_return,mean_length,penalty,model_reward,rollout_"
         "survival,q_mean,"
         "q_std,alpha,seconds";
}

std::string curve_csv_row(const CurveRow& r) {
  char buf[512];
  std::snprintf(buf, sizeof buf, "%d,%llu,%d,%lld,%.1f,%.1f,%.1f,%.4f,%.4f,%.3f,%.2f,%.3f,%.4f,%.0f",
                r.candidate, (unsigned long long)r.seed, r.epoch, (long long)r.updates, r.mean_return,
                r.std_return, r.mean_length, r.penalty, r.model_reward, r.survival, r.q_mean, r.q_std,
                r.alpha, r.seconds);
  return buf;
}

}  // namespace boms::campaign
