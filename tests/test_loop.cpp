#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "campaign/rambo_candidates.hpp"
#include "core/error.hpp"
#include "data/d4rl_hdf5.hpp"
#include "datagen/collect.hpp"
#include "datagen/datasets.hpp"
#include "dynamics/candidates.hpp"
#include "dynamics/manifest.hpp"
#include "envs/task.hpp"
#include "loop/boms_run.hpp"
#include "loop/evaluator.hpp"
#include "loop/policy_cache.hpp"
#include "loop/profile.hpp"
#include "nn/layers.hpp"
#include "nn/threads.hpp"
#include "rl/actor_file.hpp"
#include "rl/policy.hpp"
#include "rl/policy_learner.hpp"
#include "rl/stacked_mopo.hpp"
#include "session/session.hpp"

using namespace boms;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {
std::string root() {
  auto p = fs::path(BOMS_BINARY_DIR) / "test_tmp" / "loop";
  fs::create_directories(p);
  return p.string();
}

std::vector<json> records(const std::string& dir) {
  std::vector<json> out;
  std::ifstream f(dir + "/iterations.jsonl");
  std::string line;
  while (std::getline(f, line))
    if (!line.empty()) out.push_back(json::parse(line));
  return out;
}

loop::RunOptions tiny(const std::string& name) {
  loop::RunOptions o;
  o.profile = "tiny";
  o.name = name;
  o.runs_dir = root() + "/runs";
  o.data_dir = root() + "/data";
  fs::remove_all(o.runs_dir + "/" + name);
  return o;
}
}  // namespace

TEST(Profiles, AllProfilesLoadWithStrictKeys) {
  for (const char* p : {"tiny", "quick", "small", "paper"}) {
    auto prof = loop::load_profile(p);
    EXPECT_GT(prof.iterations, 0) << p;
  }
  auto paper = loop::load_profile("paper");
  EXPECT_EQ(paper.seeds * paper.keep_last, 150);  // the paper's candidate set
  EXPECT_EQ(paper.dynamics.members, 7);
  EXPECT_EQ(paper.dynamics.elites, 5);
  EXPECT_EQ(loop::mopo_for(paper, "hopper", "medium").penalty_coef, 5.0);
  EXPECT_EQ(loop::mopo_for(paper, "walker2d", "medium-replay").rollout_length, 1);
  std::string bad = root() + "/bad.toml";
  std::ofstream(bad) << "[run]\nT = 3\nepisodez = 2\n";
  try {
    loop::load_profile(bad);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("run.episodez"), std::string::npos) << e.what();
  }
  try {  // the error lists the profiles found by name
    loop::load_profile("nonexistent-profile");
    FAIL();
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("small-finetune"), std::string::npos) << e.what();
  }
}

// Every profile a doc or a results/ README names lives under configs/ and
// loads with strict keys: those found by name, the banks' and the sweeps'.
TEST(Profiles, EveryProfileUnderConfigsLoads) {
  const auto names = loop::profile_names();
  for (const char* p : {"tiny", "quick", "small", "paper", "small-finetune", "small-planner"})
    EXPECT_NE(std::find(names.begin(), names.end(), p), names.end()) << p;
  EXPECT_TRUE(std::is_sorted(names.begin(), names.end()));
  for (const auto& n : names) EXPECT_NO_THROW(loop::load_profile(n)) << n;
  int files = 0;
  for (const char* sub : {"configs/banks", "configs/experiments"})
    for (const auto& e : fs::recursive_directory_iterator(fs::path(BOMS_SOURCE_DIR) / sub)) {
      if (e.path().extension() != ".toml" ||
          e.path().string().find("/experiments/select/") != std::string::npos)
        continue;  // the [select] files are not profiles
      EXPECT_NO_THROW(loop::load_profile(e.path().string())) << e.path();
      ++files;
    }
  EXPECT_GE(files, 25);
}

TEST(BomsRun, TinyProfileLogIsCompleteAndConsistent) {
  nn::set_threads(1);
  auto o = tiny("complete");
  auto rep = loop::run_boms(o);
  auto recs = records(rep.dir);
  ASSERT_EQ(static_cast<int>(recs.size()), rep.iterations);
  std::int64_t budget = 0;
  double best = -1e300;
  struct Pooled {
    double weighted = 0, precision = 0;
  };
  std::map<int, Pooled> pooled;
  for (std::size_t k = 0; k < recs.size(); ++k) {
    const auto& r = recs[k];
    EXPECT_EQ(r.at("t").get<int>(), static_cast<int>(k) + 1);
    int c = r.at("candidate").get<int>();
    EXPECT_GE(c, 0);
    EXPECT_LT(c, rep.candidates);
    auto returns = r.at("returns").get<std::vector<double>>();
    EXPECT_EQ(static_cast<int>(returns.size()), loop::load_profile("tiny").episodes);
    double m = 0;
    for (double x : returns) m += x / returns.size();
    EXPECT_NEAR(r.at("mean_return").get<double>(), m, 1e-9);
    budget += r.at("transitions").get<std::int64_t>();
    EXPECT_EQ(r.at("budget_transitions").get<std::int64_t>(), budget);
    auto row = r.at("row").get<std::vector<double>>();
    EXPECT_EQ(static_cast<int>(row.size()), rep.candidates);
    EXPECT_EQ(row[c], 0.0);
    for (std::size_t j = 0; j < row.size(); ++j)
      if (static_cast<int>(j) != c) {
        EXPECT_GT(row[j], 0.0);
      }
    EXPECT_TRUE(r.at("posterior").contains("mean"));
    EXPECT_TRUE(r.at("posterior").contains("sd"));
    // Paper preset: the best observed candidate, each candidate's evaluations
    // pooled by precision (1 / sem^2) as the selector pools them.
    auto& pool = pooled[c];
    const double sem = r.at("sem").get<double>();
    ASSERT_GT(sem, 0.0) << "record " << k;
    pool.precision += 1.0 / (sem * sem);
    pool.weighted += m / (sem * sem);
    best = -1e300;
    for (const auto& [cand, p] : pooled) best = std::max(best, p.weighted / p.precision);
    EXPECT_NEAR(r.at("recommended_observed_mean").get<double>(), best, 1e-6);
  }
  EXPECT_EQ(rep.budget_transitions, budget);
  EXPECT_NEAR(rep.chosen_return, best, 1e-6);
  EXPECT_TRUE(fs::exists(rep.dir + "/report.md"));
  EXPECT_TRUE(fs::exists(rep.dir + "/summary.json"));
  EXPECT_TRUE(fs::exists(rep.dir + "/config.json"));
  EXPECT_GE(rep.validation_pick, 0);
  EXPECT_GE(rep.ope_pick, 0);
  // A second run into the same folder without --resume is refused.
  EXPECT_THROW(loop::run_boms([&] {
                 auto p = o;
                 return p;
               }()),
               InputError);
}

TEST(BomsRun, ResumeAfterKillContinuesWithoutRetrainingPolicies) {
  nn::set_threads(1);
  auto o = tiny("resume");
  o.baselines = false;
  o.iterations = 4;
  // Kill a child process running the loop after it has logged two iterations.
  pid_t pid = fork();
  if (pid == 0) {
    loop::RunOptions slow = o;
    slow.iterations = 1000;  // longer than we wait: the parent kills it
    try {
      loop::run_boms(slow);
    } catch (...) {
    }
    _exit(0);
  }
  std::string log = o.runs_dir + "/" + o.name + "/iterations.jsonl";
  for (int i = 0; i < 600; ++i) {
    usleep(100000);
    if (fs::exists(log) && records(o.runs_dir + "/" + o.name).size() >= 2) break;
  }
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  auto before = records(o.runs_dir + "/" + o.name);
  ASSERT_GE(before.size(), 2u);
  std::set<std::string> policies_before;
  // (.pt only: a policy the kill interrupted leaves its unlocked .claim file behind, harmlessly)
  for (auto& e : fs::directory_iterator(o.runs_dir + "/" + o.name + "/policies"))
    if (e.path().extension() == ".pt")
      policies_before.insert(e.path().filename().string() +
                             std::to_string(fs::last_write_time(e).time_since_epoch().count()));
  int done = static_cast<int>(before.size());
  o.resume = true;
  o.iterations = done + 2;
  auto rep = loop::run_boms(o);
  auto after = records(rep.dir);
  ASSERT_EQ(static_cast<int>(after.size()), done + 2);
  for (int k = 0; k < done; ++k) EXPECT_EQ(after[k].dump(), before[k].dump());  // kept as they were
  EXPECT_EQ(after[done].at("t").get<int>(), done + 1);
  EXPECT_EQ(after[done].at("budget_transitions").get<std::int64_t>(),
            before.back().at("budget_transitions").get<std::int64_t>() +
                after[done].at("transitions").get<std::int64_t>());
  // Policies of the candidates evaluated before the kill were reused, not retrained (files untouched).
  int untouched = 0;
  for (auto& e : fs::directory_iterator(o.runs_dir + "/" + o.name + "/policies"))
    untouched += policies_before.count(e.path().filename().string() +
                                       std::to_string(fs::last_write_time(e).time_since_epoch().count()));
  EXPECT_GE(untouched, static_cast<int>(policies_before.size()));
}

// The run's state is its selection session: readable by `boms select`
// (session::Session in read mode) while the run goes on, equal to the run's
// report afterwards, and its journal replays to the recorded posterior.
TEST(BomsRun, SessionIsTheRunsStateAndReadableWhileItRuns) {
  nn::set_threads(1);
  auto o = tiny("live-session");
  o.baselines = false;
  pid_t pid = fork();
  if (pid == 0) {
    loop::RunOptions slow = o;
    slow.iterations = 1000;
    try {
      loop::run_boms(slow);
    } catch (...) {
    }
    _exit(0);
  }
  const std::string sdir = o.runs_dir + "/" + o.name + "/session";
  ::setenv("BOMS_LOCK_TIMEOUT", "5", 1);
  int seen = 0;
  for (int i = 0; i < 600 && seen < 2; ++i) {
    usleep(100000);
    if (!fs::exists(sdir + "/journal.jsonl")) continue;
    auto s = session::Session::open(sdir, session::Journal::Mode::read);  // does not wait for the run to end
    seen = s.selector().n_tells();
  }
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  ASSERT_GE(seen, 2) << "the live run's session was not readable";
  // Finish the run; its report is the session's recommendation.
  o.resume = true;
  o.iterations = seen + 1;
  auto rep = loop::run_boms(o);
  auto s = session::Session::open(sdir, session::Journal::Mode::read);
  EXPECT_GE(s.selector().n_tells(), seen + 1);
  EXPECT_EQ(s.selector().recommend().candidate, rep.chosen);
  EXPECT_DOUBLE_EQ(s.selector().recommend().observed_mean, rep.chosen_return);
  EXPECT_EQ(s.transitions(), rep.budget_transitions);
  const auto tells = s.tells();
  auto recs = records(rep.dir);
  ASSERT_EQ(recs.size(), tells.size());
  // The last note's posterior is the replayed selector's.
  const int last = tells.back().at("candidate").get<int>();
  EXPECT_NEAR(tells.back().at("note").at("posterior").at("mean").get<double>(),
              s.selector().posterior().mean[last], 1e-9);
  EXPECT_EQ(s.init().at("provenance").at("distances").get<std::string>(), "model");
}

// A profile whose [select] table turns on the offline-score covariate: the
// run's session gets minus each candidate's holdout MSE as its scores (known
// before any evaluation); FQE, which a run has only for the policies it
// trains, is refused with a configuration error before anything is trained.
TEST(BomsRun, ValidationScoreCovariateReachesTheSessionAndFqeIsRefused) {
  nn::set_threads(1);
  std::ifstream in(BOMS_SOURCE_DIR "/configs/profiles/tiny.toml");
  std::stringstream text;
  text << in.rdbuf();
  for (const char* score : {"validation", "fqe"}) {
    const std::string path = root() + "/tiny-score-" + score + ".toml";
    std::ofstream(path) << text.str() << "score_prior = 0.25\nscore = \"" << score << "\"\n";
    auto o = tiny(std::string("score-") + score);
    o.profile = path;
    o.baselines = false;
    o.iterations = 2;
    if (std::string(score) == "fqe") {
      EXPECT_THROW(loop::run_boms(o), ConfigError);
      EXPECT_FALSE(fs::exists(o.runs_dir + "/" + o.name + "/session/journal.jsonl"));
      continue;
    }
    const auto rep = loop::run_boms(o);
    auto s = session::Session::open(rep.dir + "/session", session::Journal::Mode::read);
    const auto scores = s.init().at("scores").get<std::vector<double>>();
    const auto set = dynamics::CandidateSet::load(rep.dir + "/candidates/manifest.json");
    ASSERT_EQ(static_cast<int>(scores.size()), set.size());
    for (int i = 0; i < set.size(); ++i) EXPECT_DOUBLE_EQ(scores[i], -set.candidates[i].holdout_mse) << i;
    EXPECT_TRUE(s.selector().has_scores());
    EXPECT_EQ(s.selector().n_tells(), 2);
  }
}

// The fixed-policy ablation gives a full matrix up front (each candidate's
// row is the same in every record), and --oracle evaluates every candidate:
// spread ordered, one CSV row per candidate, the RMS kernel PSD.
TEST(BomsRun, FixedPolicyDistancesAndOracle) {
  nn::set_threads(1);
  auto o = tiny("oracle-uniform");
  o.distance_policy = "uniform";
  o.oracle = true;
  o.baselines = false;
  auto rep = loop::run_boms(o);
  auto recs = records(rep.dir);
  ASSERT_FALSE(recs.empty());
  std::map<int, std::vector<double>> rows;
  for (const auto& r : recs) {
    int c = r.at("candidate").get<int>();
    auto row = r.at("row").get<std::vector<double>>();
    EXPECT_EQ(row[c], 0.0);
    if (rows.count(c)) {
      EXPECT_EQ(rows[c], row);
    }
    rows[c] = row;
  }
  json s;
  std::ifstream(rep.dir + "/summary.json") >> s;
  const auto& sp = s.at("oracle").at("spread");
  EXPECT_GE(sp.at("best").get<double>(), sp.at("median").get<double>());
  EXPECT_GE(sp.at("median").get<double>(), sp.at("worst").get<double>());
  // The chosen candidate's true value (the oracle's evaluation of it) is at
  // most the best true value; its observed mean may be above (noise).
  std::map<int, double> oracle_value;
  int rows_read = 0;
  {
    std::ifstream in(rep.dir + "/oracle.csv");
    std::string line;
    std::getline(in, line);  // header: candidate,seed,epoch,holdout_mse,fqe,mean_return
    while (std::getline(in, line)) {
      const auto first = line.find(','), last = line.rfind(',');
      oracle_value[std::stoi(line.substr(0, first))] = std::stod(line.substr(last + 1));
      ++rows_read;
    }
  }
  EXPECT_EQ(rows_read, rep.candidates);  // one row per candidate, none twice
  EXPECT_EQ(static_cast<int>(oracle_value.size()), rep.candidates);
  double top = -1e300;
  for (const auto& [cand, v] : oracle_value) top = std::max(top, v);
  EXPECT_NEAR(top, sp.at("best").get<double>(), 1e-3);  // the CSV's 6 significant digits
  ASSERT_TRUE(oracle_value.count(rep.chosen)) << "candidate " << rep.chosen;
  EXPECT_LE(oracle_value.at(rep.chosen), sp.at("best").get<double>() + 1e-3);  // the CSV's rounding, as above
  EXPECT_GT(s.at("oracle").at("min_kernel_eigenvalue_rms").at("1.0x_median").get<double>(), -1e-8);
}

// A tiny run (one iteration, no baselines) for its candidate set; the
// dataset's qlearning view and the tiny MOPO settings, as a PolicyCache needs.
struct TinyCandidates {
  std::string dir;
  dynamics::CandidateSet set;
  data::Dataset d;
  rl::MopoConfig cfg;
};
TinyCandidates tiny_candidates(const std::string& name) {
  auto o = tiny(name);
  o.iterations = 1;
  o.baselines = false;
  TinyCandidates t;
  t.dir = loop::run_boms(o).dir;
  t.set = dynamics::CandidateSet::load(t.dir + "/candidates/manifest.json");
  t.d = data::qlearning_view(data::read_d4rl(t.set.dataset));
  t.cfg = loop::mopo_for(loop::load_profile("tiny"), t.set.task, "medium");
  return t;
}

// Candidates that bring their own policy (RAMBO) are used as they are.
TEST(PolicyCache, UsesACandidatesOwnPolicyWithoutTraining) {
  nn::set_threads(1);
  auto t = tiny_candidates("own-policy");
  auto& set = t.set;
  // Any cached policy becomes every candidate's own policy.
  std::string cached;
  for (auto& e : fs::directory_iterator(t.dir + "/policies"))
    if (e.path().extension() == ".pt") cached = e.path().string();
  ASSERT_FALSE(cached.empty());
  fs::copy_file(cached, t.dir + "/candidates/own.pt", fs::copy_options::overwrite_existing);
  for (auto& c : set.candidates) c.policy = "own.pt";
  set.save(t.dir + "/candidates/own.json");
  auto own = dynamics::CandidateSet::load(t.dir + "/candidates/own.json");
  loop::PolicyCache cache(t.dir + "/own-cache", own, t.d, t.cfg, 0);
  for (int i = 0; i < own.size(); ++i) {
    EXPECT_EQ(cache.path(i), t.dir + "/candidates/own.pt");
    EXPECT_TRUE(cache.has(i));
  }
  auto a = rl::actor_of(*cache.get_or_train(own.size() - 1), "own policy");
  EXPECT_EQ(cache.trained(), 0);
  auto b = rl::load_actor_file(cached, own.obs_dim, own.act_dim);
  auto pa = a->parameters(), pb = b->parameters();
  ASSERT_EQ(pa.size(), pb.size());
  for (std::size_t k = 0; k < pa.size(); ++k) EXPECT_TRUE(torch::equal(pa[k], pb[k]));
}

// [policy] seeds: under "shared" two candidates with the same weights (files
// that differ only in their metadata, so their hashes differ) get identical
// policies; under "per-candidate" they get different ones. The two modes
// never share cache files, and per-candidate keeps the keys of boms 0.2.
TEST(PolicyCache, SharedSeedsGiveTheSameModelTheSamePolicy) {
  nn::set_threads(1);
  auto t = tiny_candidates("shared-seeds");
  auto model = dynamics::load_model(t.set, 0);
  dynamics::save_candidate(model, t.dir + "/candidates/twin.pt", 99, 99, t.set.candidates[0].holdout_mse);
  dynamics::CandidateSet twins = t.set;
  twins.candidates = {t.set.candidates[0], t.set.candidates[0]};
  twins.candidates[1].file = "twin.pt";
  twins.candidates[1].hash = dynamics::file_hash(t.dir + "/candidates/twin.pt");
  ASSERT_NE(twins.candidates[0].hash, twins.candidates[1].hash);
  twins.save(t.dir + "/candidates/twins.json");
  twins = dynamics::CandidateSet::load(t.dir + "/candidates/twins.json");

  auto max_diff = [&](loop::PolicyCache& c) {
    auto a = rl::actor_of(*c.get_or_train(0), "twin 0"), b = rl::actor_of(*c.get_or_train(1), "twin 1");
    auto pa = a->parameters(), pb = b->parameters();
    double m = 0;
    for (std::size_t k = 0; k < pa.size(); ++k) m = std::max(m, (pa[k] - pb[k]).abs().max().item<double>());
    return m;
  };
  const std::string dir = t.dir + "/shared-seeds-cache";
  fs::remove_all(dir);
  loop::PolicyCache shared(dir, twins, t.d, t.cfg, 7, rl::PolicySeeds::shared);
  loop::PolicyCache own(dir, twins, t.d, t.cfg, 7, rl::PolicySeeds::per_candidate);
  EXPECT_EQ(shared.seed_of(0), shared.seed_of(1));
  EXPECT_NE(own.seed_of(0), own.seed_of(1));
  EXPECT_EQ(own.seed_of(0), loop::mopo_policy_seed(7, twins.candidates[0].hash)) << "the 0.2 derivation";
  EXPECT_NE(shared.path(0), own.path(0)) << "the modes are keyed apart";
  EXPECT_EQ(own.path(0), loop::PolicyCache(dir, twins, t.d, t.cfg, 7).path(0))
      << "per-candidate keeps the old keys";
  EXPECT_EQ(max_diff(shared), 0.0) << "same model, same seed streams: the same policy";
  EXPECT_GT(max_diff(own), 1e-3) << "same model, different seeds: different policies";
  EXPECT_EQ(shared.trained() + own.trained(), 4);

  // The profile setting, and a clear error for an unknown mode.
  EXPECT_EQ(loop::load_profile("tiny").policy_seeds, rl::PolicySeeds::shared);
  const std::string bad = t.dir + "/bad-seeds.toml";
  std::ofstream(bad) << "[policy]\nseeds = \"per-model\"\n";
  try {
    loop::load_profile(bad);
    ADD_FAILURE() << "an unknown seeds mode was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("policy.seeds"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("shared or per-candidate"), std::string::npos) << e.what();
  }
}

// A process that finds another one training the same policy (its claim held)
// waits, then uses that policy instead of training its own; if the other one
// dies without a result, it trains the policy itself.
TEST(PolicyCache, WaitsForAnotherProcessTrainingTheSamePolicy) {
  nn::set_threads(1);
  auto t = tiny_candidates("claims");
  auto& set = t.set;
  auto& d = t.d;
  auto& cfg = t.cfg;
  const std::string dir = t.dir + "/claims-cache";
  // The run's own cache holds the policy of the candidate it evaluated: the donor.
  loop::PolicyCache donor(t.dir + "/policies", set, d, cfg, 0, loop::load_profile("tiny").policy_seeds);
  int k = 0;
  while (k < set.size() && !donor.has(k)) ++k;
  ASSERT_LT(k, set.size());

  for (bool holder_delivers : {true, false}) {
    fs::remove_all(dir);
    loop::PolicyCache cache(dir, set, d, cfg, 0);
    const std::string claim = cache.path(k) + ".claim", target = cache.path(k), tmp = target + ".tmp-child";
    std::ifstream in(donor.path(k), std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ASSERT_FALSE(bytes.empty());
    // The "other process": a child that takes the claim, holds it 1.5 s, then
    // either puts the donor's policy in place (write + rename, as a save does)
    // or dies without one. Only system calls after fork.
    int ready[2];
    ASSERT_EQ(::pipe(ready), 0);
    pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      int fd = ::open(claim.c_str(), O_CREAT | O_RDWR, 0644);
      if (fd < 0 || ::flock(fd, LOCK_EX) != 0) ::_exit(1);
      if (::write(ready[1], "x", 1) != 1) ::_exit(1);
      ::usleep(1500 * 1000);
      if (holder_delivers) {
        int out = ::open(tmp.c_str(), O_CREAT | O_WRONLY | O_TRUNC, 0644);
        if (out < 0 || ::write(out, bytes.data(), bytes.size()) != static_cast<ssize_t>(bytes.size()))
          ::_exit(1);
        ::close(out);
        if (::rename(tmp.c_str(), target.c_str()) != 0) ::_exit(1);
      }
      ::_exit(0);  // the kernel releases the lock
    }
    char c;
    ASSERT_EQ(::read(ready[0], &c, 1), 1);
    ::close(ready[0]);
    ::close(ready[1]);
    EXPECT_FALSE(cache.train_unless_claimed(k));  // claimed: skipped, not waited for
    EXPECT_EQ(cache.trained(), 0);
    auto t0 = std::chrono::steady_clock::now();
    cache.get_or_train(k);  // waits for the claim
    double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    int status = 0;
    ::waitpid(pid, &status, 0);
    EXPECT_EQ(WEXITSTATUS(status), 0);
    EXPECT_GE(waited, 1.0) << "did not wait for the claim";
    EXPECT_EQ(cache.trained(), holder_delivers ? 0 : 1);
    EXPECT_TRUE(cache.has(k));
    EXPECT_FALSE(cache.train_unless_claimed(k));  // cached now
  }
}

// Training several candidates' policies together gives each the policy its
// single training gives (same seed, float tolerance), skips cached and claimed
// candidates, and leaves no claim behind.
TEST(PolicyCache, BatchTrainingEqualsSingleTrainingAndSkipsClaimed) {
  nn::set_threads(1);
  auto t = tiny_candidates("batch");
  ASSERT_GE(t.set.size(), 4);
  const std::string single_dir = t.dir + "/single-cache", batch_dir = t.dir + "/batch-cache";
  fs::remove_all(single_dir);
  fs::remove_all(batch_dir);
  loop::PolicyCache single(single_dir, t.set, t.d, t.cfg, 5), batch(batch_dir, t.set, t.d, t.cfg, 5);
  for (int i : {0, 2, 3}) single.get_or_train(i);
  // Candidate 3 is already cached in the batch cache; candidate 1 is claimed by "another process".
  fs::create_directories(batch_dir);
  fs::copy_file(single.path(3), batch.path(3));
  int fd = ::open((batch.path(1) + ".claim").c_str(), O_CREAT | O_RDWR, 0644);
  ASSERT_GE(fd, 0);
  pid_t pid = ::fork();
  if (pid == 0) {  // holds the claim in a separate open file description until killed
    int cfd = ::open((batch.path(1) + ".claim").c_str(), O_RDWR);
    if (cfd < 0 || ::flock(cfd, LOCK_EX) != 0) ::_exit(1);
    ::pause();
    ::_exit(0);
  }
  while (::flock(fd, LOCK_EX | LOCK_NB) == 0) {  // wait until the child holds it
    ::flock(fd, LOCK_UN);
    ::usleep(10000);
  }
  auto trained = batch.train_batch_unless_claimed({0, 1, 2, 3});
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
  ::close(fd);
  EXPECT_EQ(trained, (std::vector<int>{0, 2}));
  EXPECT_EQ(batch.trained(), 2);
  EXPECT_FALSE(batch.has(1));
  for (int i : {0, 2}) {
    auto a = rl::load_actor_file(single.path(i), t.set.obs_dim, t.set.act_dim);
    auto b = rl::load_actor_file(batch.path(i), t.set.obs_dim, t.set.act_dim);
    auto pa = a->parameters(), pb = b->parameters();
    for (std::size_t k = 0; k < pa.size(); ++k)
      EXPECT_LT((pa[k] - pb[k]).abs().max().item<double>(), 1e-4) << "candidate " << i << " tensor " << k;
  }
  for (auto& e : fs::directory_iterator(batch_dir))  // only the other process's claim file is left
    if (e.path().extension() == ".claim") {
      EXPECT_EQ(e.path().string(), batch.path(1) + ".claim");
    }
}

// A stacked batch interrupted after an epoch resumes from the state the cache
// keeps for it (batch_state_dir) and saves the policies an uninterrupted batch
// saves; the state is removed once they are saved, and an unreadable state is
// refused with the file named.
TEST(PolicyCache, AnInterruptedBatchResumesFromItsState) {
  nn::set_threads(1);
  auto t = tiny_candidates("batch-resume");
  ASSERT_GE(t.set.size(), 2);
  ASSERT_EQ(t.cfg.epochs, 2);
  const std::string whole_dir = t.dir + "/whole-cache", resumed_dir = t.dir + "/resumed-cache",
                    bad_dir = t.dir + "/bad-cache";
  for (const auto& d : {whole_dir, resumed_dir, bad_dir}) fs::remove_all(d);
  loop::PolicyCache whole(whole_dir, t.set, t.d, t.cfg, 5), resumed(resumed_dir, t.set, t.d, t.cfg, 5),
      bad(bad_dir, t.set, t.d, t.cfg, 5);
  EXPECT_EQ(whole.train_batch_unless_claimed({0, 1}), (std::vector<int>{0, 1}));
  EXPECT_FALSE(fs::exists(whole.batch_state_dir({0, 1})));

  // The interruption: the same stacked training, stopped during epoch 2's report.
  std::vector<dynamics::ProbabilisticEnsemble> models;
  std::vector<std::uint64_t> seeds;
  for (int i : {0, 1}) {
    models.push_back(dynamics::load_model(t.set, i));
    seeds.push_back(loop::mopo_policy_seed(5, t.set.candidates[i].hash));
  }
  const std::string state = resumed.batch_state_dir({0, 1});
  EXPECT_NE(state, resumed.batch_state_dir({0, 2}));
  EXPECT_EQ(state.rfind(resumed_dir + "/", 0), 0u);
  struct Stop {};
  try {
    rl::StackedMopo(t.set.task, t.d, models, t.cfg, seeds)
        .train(
            [](int epoch, const std::vector<rl::MopoStats>&) {
              if (epoch == 2) throw Stop{};
            },
            state);
    FAIL() << "not interrupted";
  } catch (const Stop&) {
  }
  ASSERT_EQ(rl::StackedMopo::checkpoint_epoch(state), 1);
  fs::copy(state, bad.batch_state_dir({0, 1}), fs::copy_options::recursive);
  std::ofstream(bad.batch_state_dir({0, 1}) + "/epoch.txt") << "one\n";

  EXPECT_EQ(resumed.train_batch_unless_claimed({0, 1}), (std::vector<int>{0, 1}));
  EXPECT_FALSE(fs::exists(state));
  for (int i : {0, 1}) {
    auto a = rl::load_actor_file(whole.path(i), t.set.obs_dim, t.set.act_dim);
    auto b = rl::load_actor_file(resumed.path(i), t.set.obs_dim, t.set.act_dim);
    auto pa = a->parameters(), pb = b->parameters();
    for (std::size_t k = 0; k < pa.size(); ++k)
      EXPECT_TRUE(torch::equal(pa[k], pb[k])) << "candidate " << i << " tensor " << k;
  }
  try {
    bad.train_batch_unless_claimed({0, 1});
    FAIL() << "an unreadable batch state was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("epoch.txt"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(bad.has(0));
}

// The policy-learner seam: the cache trains through whatever learner it is
// given, keys files by the learner's settings, and loads them back untrained.
TEST(PolicyCache, TrainsThroughTheLearnerItIsGivenAndKeysByItsSettings) {
  nn::set_threads(1);
  auto t = tiny_candidates("learner");
  auto prof = loop::load_profile("tiny");
  auto mopo = loop::learner_for(prof, t.set.task, "medium");
  prof.policy_method = "rambo";
  auto rambo = loop::learner_for(prof, t.set.task, "medium");
  EXPECT_EQ(mopo->method(), "mopo");
  EXPECT_EQ(rambo->method(), "rambo");
  const std::string dir = t.dir + "/learner-cache";
  fs::remove_all(dir);
  loop::PolicyCache by_mopo(dir, t.set, t.d, mopo, 5), by_rambo(dir, t.set, t.d, rambo, 5);
  EXPECT_NE(by_mopo.path(0), by_rambo.path(0)) << "different learners, different cache keys";
  // The MOPO learner keeps the cache keys of the MopoConfig constructor (earlier caches stay valid).
  EXPECT_EQ(by_mopo.path(0), loop::PolicyCache(dir, t.set, t.d, t.cfg, 5).path(0));
  by_rambo.get_or_train(0);
  EXPECT_EQ(by_rambo.trained(), 1);
  EXPECT_FALSE(by_mopo.has(0));
  loop::PolicyCache again(dir, t.set, t.d, rambo, 5);
  auto a = rl::actor_of(*again.get_or_train(0), "rambo policy");
  EXPECT_EQ(again.trained(), 0) << "loaded, not trained";
  EXPECT_TRUE(a->parameters().size() > 0);
  prof.policy_method = "cql";
  EXPECT_THROW(loop::learner_for(prof, t.set.task, "medium"), ConfigError);
}

// RAMBO from several starts (the candidate set of a RAMBO bank): one folder per
// start, one manifest over all whose candidates bring their policies; a rerun
// trains nothing, and a start cut short is trained again, alone.
TEST(RamboCandidates, SeveralStartsMakeOneResumableSet) {
  nn::set_threads(1);
  auto t = tiny_candidates("rambo-starts");
  ASSERT_GE(t.set.size(), 2);
  rl::RamboConfig cfg = loop::rambo_for(loop::load_profile("tiny"), t.set.task, "medium");
  cfg.policy.epochs = 2;
  cfg.bc_epochs = 0;
  cfg.adv_steps = 5;
  const std::string out = t.dir + "/rambo-starts";
  fs::remove_all(out);
  const std::vector<int> starts{t.set.size() - 1, 0};
  std::vector<int> trained;
  auto on_eval = [&](int start, const campaign::RamboEpoch& e) {
    if (e.epoch == cfg.policy.epochs) trained.push_back(start);
  };
  EXPECT_EQ(campaign::rambo_saved_epochs(2, 1), (std::vector<int>{1, 2}));
  EXPECT_EQ(campaign::rambo_saved_epochs(5, 2), (std::vector<int>{2, 4, 5}));
  auto all = campaign::train_rambo_candidate_starts(t.set, starts, t.d, cfg, out, 1, 100, 1, 3, on_eval);
  EXPECT_EQ(trained, starts);
  ASSERT_EQ(all.size(), 4);
  auto loaded = dynamics::CandidateSet::load(out + "/manifest.json");
  ASSERT_EQ(loaded.size(), 4);
  for (int k = 0; k < 2; ++k) {
    auto sub = dynamics::CandidateSet::load(out + "/start-" + std::to_string(starts[k]) + "/manifest.json");
    ASSERT_EQ(sub.size(), 2);
    for (int e = 0; e < 2; ++e) {
      const int i = 2 * k + e;
      EXPECT_EQ(loaded.candidates[i].hash, sub.candidates[e].hash);
      EXPECT_EQ(loaded.candidates[i].epoch, e + 1);
      EXPECT_EQ(fs::canonical(loaded.path(i)), fs::canonical(sub.path(e)));
      EXPECT_TRUE(fs::exists(loaded.policy_path(i))) << loaded.policy_path(i);
    }
  }
  EXPECT_NE(loaded.candidates[0].hash, loaded.candidates[2].hash) << "two starts, two models";
  loop::PolicyCache cache(t.dir + "/rambo-starts-cache", loaded, t.d, t.cfg, 0);
  for (int i = 0; i < loaded.size(); ++i)
    EXPECT_TRUE(cache.has(i)) << "candidate " << i << " brings its policy";

  trained.clear();
  auto again = campaign::train_rambo_candidate_starts(t.set, starts, t.d, cfg, out, 1, 100, 1, 3, on_eval);
  EXPECT_TRUE(trained.empty()) << "a rerun trains nothing";
  ASSERT_EQ(again.size(), 4);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(again.candidates[i].hash, loaded.candidates[i].hash);

  // The second start interrupted after its first saved epoch: only it is trained again.
  const std::string cut = out + "/start-0/manifest.json";
  auto partial = dynamics::CandidateSet::load(cut);
  partial.candidates.resize(1);
  partial.save(cut);
  trained.clear();
  auto resumed = campaign::train_rambo_candidate_starts(t.set, starts, t.d, cfg, out, 1, 100, 1, 3, on_eval);
  EXPECT_EQ(trained, std::vector<int>{0});
  EXPECT_EQ(resumed.size(), 4);
  EXPECT_EQ(resumed.candidates[0].hash, loaded.candidates[0].hash);

  // Another --save-every: the saved epochs differ, so both starts are trained again.
  trained.clear();
  auto every2 = campaign::train_rambo_candidate_starts(t.set, starts, t.d, cfg, out, 2, 100, 1, 3, on_eval);
  EXPECT_EQ(trained, starts);
  EXPECT_EQ(every2.size(), 2);

  EXPECT_THROW(campaign::train_rambo_candidate_starts(t.set, {0, 0}, t.d, cfg, out, 1, 100, 1, 3, on_eval),
               InputError);
  EXPECT_THROW(
      campaign::train_rambo_candidate_starts(t.set, {t.set.size()}, t.d, cfg, out, 1, 100, 1, 3, on_eval),
      InputError);
}

TEST(BomsRun, ReproduceCommandKeepsEveryResultChangingOption) {
  loop::RunOptions o;
  o.seed = 3;
  o.kind = "medium-replay";
  o.dataset_file = "/data/my file's.hdf5";
  o.manifest = "runs/x/candidates/manifest.json";
  o.distance_policy = "model-free";
  o.baselines = false;
  o.oracle = true;
  const auto c = loop::reproduce_command(o, "walker2d", "small", 10, 5);
  EXPECT_EQ(c,
            "boms --seed 3 run --task walker2d --kind medium-replay --profile small --T 10 --episodes 5 "
            "--dataset '/data/my file'\\''s.hdf5' --candidates runs/x/candidates/manifest.json "
            "--distance-policy model-free --no-baselines --oracle");
  loop::RunOptions d;
  EXPECT_EQ(loop::reproduce_command(d, "hopper", "quick", 5, 5),
            "boms --seed 0 run --task hopper --kind medium --profile quick --T 5 --episodes 5");
}

// A run name with quotes, `;`, `$(...)` and spaces is a folder name and
// nothing else: the plot's child process gets it as one argv entry (no shell),
// so nothing it spells out runs. A name that is a path is refused.
TEST(BomsRun, HostileRunNameRunsNothing) {
  auto o = tiny("x';touch PWNED;' $(touch PWNED2) \"q\"");
  o.iterations = 1;
  o.baselines = false;
  const auto cwd = fs::current_path();
  fs::current_path(root());
  fs::remove("PWNED");
  fs::remove("PWNED2");
  loop::RunReport rep;
  EXPECT_NO_THROW(rep = loop::run_boms(o));
  fs::current_path(cwd);
  EXPECT_EQ(fs::path(rep.dir).filename().string(), o.name);
  EXPECT_TRUE(fs::exists(rep.dir + "/report.md"));
  for (const auto& where : {fs::path(root()), fs::path(o.runs_dir), cwd}) {
    EXPECT_FALSE(fs::exists(where / "PWNED")) << where;
    EXPECT_FALSE(fs::exists(where / "PWNED2")) << where;
  }
  for (const char* bad : {"../escape", "a/b", "..", ""}) {
    if (std::string(bad).empty()) continue;  // empty = the default name
    auto b = tiny("ok");
    b.name = bad;
    EXPECT_THROW(loop::run_boms(b), InputError) << bad;
  }
}

// The random and expert kinds run end to end with their own offline defaults
// (random: the MOPO authors' configs; expert: the medium-expert row), and the
// summary says where those came from.
TEST(BomsRun, RandomAndExpertKindsRunWithTheirOwnDefaults) {
  nn::set_threads(1);
  for (const char* kind : {"random", "expert"}) {
    auto o = tiny(std::string("kind-") + kind);
    o.kind = kind;
    o.iterations = 1;
    o.baselines = false;
    loop::RunReport rep;
    ASSERT_NO_THROW(rep = loop::run_boms(o)) << kind;
    EXPECT_EQ(rep.iterations, 1) << kind;
    std::ifstream in(rep.dir + "/summary.json");
    const auto s = nlohmann::json::parse(in);
    EXPECT_EQ(s.at("kind").get<std::string>(), kind);
    EXPECT_EQ(s.at("offline_defaults_from").get<std::string>(),
              envs::task_spec("hopper").defaults(kind)->source);
    EXPECT_NE(s.at("dataset").get<std::string>().find(std::string("hopper-") + kind), std::string::npos)
        << kind;
  }
}

// Re-reporting a finished run (--resume) keeps the stage times of the
// processes that did the work: they are carried, not zeroed.
TEST(BomsRun, ResumedRunKeepsItsEarlierStageTimes) {
  nn::set_threads(1);
  auto o = tiny("times");
  o.iterations = 1;
  o.baselines = false;
  const auto first = loop::run_boms(o);
  auto seconds = [&] {
    return nlohmann::json::parse(std::ifstream(first.dir + "/summary.json")).at("seconds");
  };
  const auto s1 = seconds();
  ASSERT_GT(s1.at("dynamics").get<double>(), 0.0);
  o.resume = true;
  (void)loop::run_boms(o);
  const auto s2 = seconds();
  for (const char* k : {"dataset", "dynamics", "policies", "evaluation", "distance"})
    EXPECT_GE(s2.at(k).get<double>(), s1.at(k).get<double>()) << k;
}

TEST(Spread, BestMedianWorstWithTheMiddleTwoAveragedForAnEvenCount) {
  auto odd = loop::spread_of({5.0, 1.0, 3.0});
  EXPECT_EQ(odd.best, 5.0);
  EXPECT_EQ(odd.median, 3.0);
  EXPECT_EQ(odd.worst, 1.0);
  auto even = loop::spread_of({4.0, 1.0, 10.0, 2.0});
  EXPECT_EQ(even.median, 3.0);  // (2 + 4) / 2, not the upper middle 4
  EXPECT_EQ(even.best, 10.0);
  EXPECT_EQ(loop::spread_of({7.0}).median, 7.0);
  EXPECT_THROW(loop::spread_of({}), InputError);
}

// A manipulation task end to end: door-medium-expert made by its scripted
// behaviors, and success rates in the iterations, the summary and the report.
TEST(BomsRun, DoorRunsEndToEndAndReportsSuccessRates) {
  nn::set_threads(1);
  auto o = tiny("door");
  o.task = "door";
  o.kind = "medium-expert";
  o.iterations = 2;
  loop::RunReport rep;
  ASSERT_NO_THROW(rep = loop::run_boms(o));
  EXPECT_EQ(rep.iterations, 2);
  const auto recs = records(rep.dir);
  ASSERT_EQ(recs.size(), 2u);
  double wins = 0, n = 0;
  for (const auto& r : recs) {
    const auto s = r.at("successes").get<std::vector<int>>();
    EXPECT_EQ(s.size(), r.at("returns").size());
    for (int x : s) {
      EXPECT_TRUE(x == 0 || x == 1);
      if (r.at("candidate").get<int>() == rep.chosen) wins += x, n += 1;
    }
    EXPECT_EQ(r.at("transitions").get<int>(), 500 * static_cast<int>(s.size()));  // never terminated
  }
  EXPECT_DOUBLE_EQ(rep.chosen_success, wins / n);
  EXPECT_GE(rep.validation_success, 0.0);
  EXPECT_LE(rep.ope_success, 1.0);
  std::ifstream in(rep.dir + "/summary.json");
  const auto s = nlohmann::json::parse(in);
  EXPECT_DOUBLE_EQ(s.at("chosen_success_rate").get<double>(), rep.chosen_success);
  EXPECT_TRUE(s.at("baselines").at("ope").contains("success_rate"));
  EXPECT_EQ(s.at("score_name").get<std::string>(), envs::task_spec("door").score_name);
  std::ifstream md(rep.dir + "/report.md");
  std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("success rate |"), std::string::npos);
}

// pen runs on a D4RL-layout file the user brings (--dataset), with the
// paper's K = 20 episodes unless --episodes says otherwise; of its protocol
// datasets, human is refused (boms makes no demonstrations) and expert is
// made with the committed pen expert (assets/behavior/pen-expert.pt).
TEST(BomsRun, PenRunsOnAUsersDatasetWithTwentyEpisodesPerEvaluation) {
  nn::set_threads(1);
  const std::string file = root() + "/pen-user.hdf5";
  auto d = datagen::collect_dataset("pen", envs::random_policy(4), 4000, 4, 8);
  d.metadata["kind"] = "expert";
  data::write_d4rl(file, d);
  auto o = tiny("pen");
  o.task = "pen";
  o.kind = "expert";
  o.dataset_file = file;
  o.iterations = 1;
  o.baselines = false;
  loop::RunReport rep;
  ASSERT_NO_THROW(rep = loop::run_boms(o));
  const auto recs = records(rep.dir);
  ASSERT_EQ(recs.size(), 1u);
  EXPECT_EQ(recs[0].at("returns").size(), 20u);  // tiny's K is 2; pen's own K wins
  EXPECT_EQ(recs[0].at("successes").size(), 20u);
  // No human demonstrations by protocol; the expert kind uses the committed pen expert.
  EXPECT_THROW(datagen::make_dataset({"pen", "human", 1000, 0, root() + "/data", "", false}), InputError);
  const auto e = datagen::make_dataset({"pen", "expert", 500, 0, root() + "/data", "", false});
  EXPECT_EQ(e.size(), 500);
  EXPECT_EQ(e.obs_dim, 45);
  EXPECT_EQ(e.metadata.at("kind"), "expert");
}
