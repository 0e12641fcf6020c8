// `boms run` end to end on the tiny profile: its log, resume, session, baselines, fixed-policy
// distances, the oracle, hostile names, other kinds and the manipulation tasks.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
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
#include "loop_test_util.hpp"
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
using test::records;
using test::tiny;

namespace {
[[maybe_unused]] std::string root() { return test::loop_root(); }
}  // namespace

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
  // The report's regrets: the chosen candidate's at its oracle mean, Random's
  // exact expectation with the same T, both between 0 and best - worst.
  ASSERT_TRUE(rep.has_oracle);
  EXPECT_NEAR(rep.oracle_best, sp.at("best").get<double>(), 1e-9);
  EXPECT_NEAR(rep.regret_boms, rep.oracle_best - oracle_value.at(rep.chosen), 1e-3);
  EXPECT_EQ(rep.random_T, std::min(rep.iterations, rep.candidates));
  for (double r : {rep.regret_boms, rep.regret_random}) {
    EXPECT_GE(r, -1e-9);
    EXPECT_LE(r, rep.oracle_best - rep.oracle_worst + 1e-9);
  }
  // Random's expectation with T picks lies below the mean candidate's regret (T >= 1).
  double mean = 0;
  for (const auto& [cand, v] : oracle_value) mean += v / oracle_value.size();
  EXPECT_LE(rep.regret_random, rep.oracle_best - mean + 1e-3);
}

// [run] oracle = true in a profile runs the oracle without the flag; --no-oracle wins.
TEST(BomsRun, ProfileOracleAndNoOracle) {
  nn::set_threads(1);
  const std::string toml = root() + "/tiny-oracle.toml";
  {
    std::ifstream in(std::string(BOMS_SOURCE_DIR) + "/configs/profiles/tiny.toml");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto at = text.find("[run]\n");
    ASSERT_NE(at, std::string::npos);
    text.insert(at + 6, "oracle = true\n");
    std::ofstream(toml) << text;
  }
  auto o = tiny("profile-oracle");
  o.profile = toml;
  o.baselines = false;
  const auto rep = loop::run_boms(o);
  EXPECT_TRUE(rep.has_oracle);
  EXPECT_TRUE(fs::exists(rep.dir + "/oracle.json"));
  auto off = tiny("profile-no-oracle");
  off.profile = toml;
  off.baselines = false;
  off.no_oracle = true;
  const auto none = loop::run_boms(off);
  EXPECT_FALSE(none.has_oracle);
  EXPECT_FALSE(fs::exists(none.dir + "/oracle.json"));
  EXPECT_TRUE(loop::load_profile("quick").oracle);  // make run shows every pick's regret
}

// The report's normalized regret is the paper's (100 x regret / best); where the best return is <= 0
// it is undefined, and the report says "n/a" rather than a number.
TEST(BomsRun, NormalizedRegretIsUndefinedWithoutAPositiveBest) {
  EXPECT_EQ(loop::paper_normalized_text(25.0, 500.0), "5.0");
  EXPECT_EQ(loop::paper_normalized_text(0.0, 500.0), "0.0");
  EXPECT_EQ(loop::paper_normalized_text(500.0, 500.0), "100.0");
  EXPECT_EQ(loop::paper_normalized_text(10.0, 0.0), "n/a");
  EXPECT_EQ(loop::paper_normalized_text(10.0, -92.9), "n/a");
  EXPECT_EQ(loop::paper_normalized_text(10.0, std::nan("")), "n/a");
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
  auto d = datagen::collect_dataset(envs::task_spec("pen"), envs::random_policy(4), 4000, 4, 8);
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
