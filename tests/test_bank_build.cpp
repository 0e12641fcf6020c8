// `boms bank build` on the tiny profile: a complete bank, resumed without
// recomputing finished candidates, and the same bank from two ranks as from one.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "bank/bank.hpp"
#include "campaign/bank_build.hpp"
#include "core/error.hpp"
#include "nn/threads.hpp"

using namespace boms;
namespace fs = std::filesystem;

namespace {

std::string root() {
  auto r = fs::path(BOMS_BINARY_DIR) / "test_tmp" / "bank_build";
  fs::create_directories(r);
  return r.string();
}

campaign::BankBuildOptions tiny(const std::string& name) {
  campaign::BankBuildOptions o;
  o.run.profile = "tiny";
  o.run.name = name;
  o.run.runs_dir = root() + "/runs";
  o.run.data_dir = root() + "/data";
  o.episodes = 3;
  o.out = root() + "/" + name + ".json";
  o.command = "test";
  return o;
}

void clear_launcher() {
  for (const char* v : {"OMPI_COMM_WORLD_RANK", "OMPI_COMM_WORLD_SIZE", "PMI_RANK", "PMI_SIZE",
                        "SLURM_PROCID", "SLURM_NTASKS"})
    unsetenv(v);
}

}  // namespace

// Planner policies (configs/profiles/tiny-planner.toml) through every
// consumer: evaluation, FQE, distance rows and the bank's entries; the prior
// is trained once for the set and the policy files are planner files.
TEST(BankBuild, PlannerPoliciesFillEveryEntry) {
  nn::set_threads(1);
  clear_launcher();
  auto o = tiny("planner");
  o.run.profile = "tiny-planner";
  fs::remove_all(o.run.runs_dir + "/planner");
  const auto r = campaign::build_bank(o);
  EXPECT_EQ(r.computed, r.n);
  const bank::Bank b = bank::read_bank(r.bank_file);
  ASSERT_EQ(b.n(), 6);
  EXPECT_EQ(b.built_with.at("policy_method"), "planner");
  EXPECT_EQ(b.built_with.at("policy_seeds"), "shared");
  for (const auto& c : b.candidates) {
    EXPECT_EQ(c.returns.size(), 3u);
    for (double x : c.returns) EXPECT_TRUE(std::isfinite(x));
    EXPECT_TRUE(std::isfinite(c.fqe));
  }
  for (const auto& v : campaign::bank_row_variants()) {
    ASSERT_TRUE(b.distances.count(v)) << v;
    EXPECT_TRUE(b.distances.at(v).allFinite()) << v;
  }
  EXPECT_GT(b.distances.at("paper")(0, 1), 0.0);
  int priors = 0, planners = 0;
  for (const auto& e : fs::directory_iterator(r.work_dir + "/../policies")) {
    const std::string f = e.path().filename().string();
    priors += f.rfind("planner-prior-", 0) == 0 && e.path().extension() == ".pt";
    planners += f.size() > 13 && f.substr(f.size() - 13) == ".planner.json";
  }
  EXPECT_EQ(priors, 1);
  EXPECT_EQ(planners, 6);
  EXPECT_EQ(b.built_with.at("previous_actions"), "data");

  // An entry from before the rows and FQE asked the planner with the data's
  // previous actions keeps its episodes and gets its rows and estimate again.
  const std::string p = r.work_dir + "/candidate-2.json";
  nlohmann::json j = nlohmann::json::parse(std::ifstream(p));
  j.erase("previous_actions");
  j.at("fqe") = 123.0;
  j.at("returns") = std::vector<double>{1, 2, 3};
  for (auto& [name, row] : j.at("rows").items()) row = std::vector<double>(row.size(), 7.0);
  std::ofstream(p) << j.dump() << "\n";
  const auto again = campaign::build_bank(o);
  EXPECT_EQ(again.computed, 1);
  const bank::Bank c = bank::read_bank(again.bank_file);
  EXPECT_EQ(c.candidates[2].returns, (std::vector<double>{1, 2, 3})) << "its episodes were redone";
  EXPECT_EQ(c.candidates[2].fqe, b.candidates[2].fqe);
  for (const auto& v : campaign::bank_row_variants())
    EXPECT_EQ(c.distances.at(v).row(2), b.distances.at(v).row(2)) << v;
}

// Finetune policies (configs/profiles/tiny-finetune.toml) through the bank
// builder: the base is trained once for the set, every entry is filled, and
// the bank records the method; in a run folder whose entries were computed
// with other (MOPO) policies, none of those entries is reused.
TEST(BankBuild, FinetunePoliciesFillEveryEntry) {
  nn::set_threads(1);
  clear_launcher();
  auto o = tiny("finetune");
  fs::remove_all(o.run.runs_dir + "/finetune");
  const auto mopo = campaign::build_bank(o);  // the same run folder with MOPO policies first
  EXPECT_EQ(mopo.computed, mopo.n);
  o.run.profile = "tiny-finetune";
  const auto r = campaign::build_bank(o);
  EXPECT_EQ(r.computed, r.n) << "entries of the MOPO policies were reused for the finetune bank";
  const bank::Bank b = bank::read_bank(r.bank_file);
  ASSERT_EQ(b.n(), 6);
  EXPECT_EQ(b.built_with.at("policy_method"), "finetune");
  EXPECT_NE(b.built_with.at("policy_settings").find("U 100"), std::string::npos);
  for (const auto& c : b.candidates) {
    EXPECT_EQ(c.returns.size(), 3u);
    for (double x : c.returns) EXPECT_TRUE(std::isfinite(x));
    EXPECT_TRUE(std::isfinite(c.fqe));
  }
  EXPECT_GT(b.distances.at("paper")(0, 1), 0.0);
  int bases = 0, actors = 0;
  for (const auto& e : fs::directory_iterator(r.work_dir + "/../policies")) {
    const std::string f = e.path().filename().string();
    bases += f.rfind("finetune-base-", 0) == 0 && fs::is_directory(e.path());
    actors += e.path().extension() == ".pt" && f != "model-free.pt";  // the fixed-policy rows' own policy
  }
  EXPECT_EQ(bases, 1);
  EXPECT_EQ(actors, 12);  // 6 MOPO and 6 finetune policies, keyed apart
}

// --rows: only the named distance variants are computed and stored (the
// whole-matrix ones always are), the choice is recorded, more rows can be
// added later without recomputing an entry, and an unknown name is refused
// before any work.
TEST(BankBuild, RowsOptionComputesOnlyTheNamedVariants) {
  nn::set_threads(1);
  clear_launcher();
  auto o = tiny("rows");
  o.rows = {"rms", "paper"};
  fs::remove_all(o.run.runs_dir + "/rows");
  const auto r = campaign::build_bank(o);
  const bank::Bank b = bank::read_bank(r.bank_file);
  EXPECT_EQ(b.built_with.at("rows"), "rms,paper");
  EXPECT_TRUE(b.distances.count("paper") && b.distances.count("rms"));
  EXPECT_FALSE(b.distances.count("paper-l20"));
  for (const auto& v : campaign::bank_matrix_variants()) EXPECT_TRUE(b.distances.count(v)) << v;
  // More rows later: each entry keeps its episodes and rows and gets only the new ones.
  o.rows = {"rms", "paper", "paper-l5"};
  const auto more = campaign::build_bank(o);
  EXPECT_EQ(more.reused, 0);
  EXPECT_EQ(more.computed, more.n);
  const bank::Bank b2 = bank::read_bank(more.bank_file);
  for (int i = 0; i < b.n(); ++i) EXPECT_EQ(b2.candidates[i].returns, b.candidates[i].returns) << i;
  EXPECT_EQ(b2.distances.at("paper"), b.distances.at("paper"));
  EXPECT_EQ(b2.distances.at("rms"), b.distances.at("rms"));
  ASSERT_TRUE(b2.distances.count("paper-l5"));
  EXPECT_GT(b2.distances.at("paper-l5")(0, 1), 0.0);

  // [distance] multistep_states: the multi-step rows on the first M states,
  // the one-step rows on all of them. M = all the states is the default.
  const auto with_multistep = [&](int m, const std::string& name) {
    const std::string toml = root() + "/tiny-" + name + ".toml";
    std::ifstream in(std::string(BOMS_SOURCE_DIR) + "/configs/profiles/tiny.toml");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto at = text.find("[distance]\n");
    EXPECT_NE(at, std::string::npos);
    text.insert(at + 11, "multistep_states = " + std::to_string(m) + "\n");
    std::ofstream(toml) << text;
    auto p = tiny(name);
    p.run.profile = toml;
    p.run.manifest = o.run.runs_dir + "/rows/candidates/manifest.json";
    p.policies = o.run.runs_dir + "/rows/policies";
    p.rows = o.rows;
    fs::remove_all(p.run.runs_dir + "/" + name);
    return bank::read_bank(campaign::build_bank(p).bank_file);
  };
  const bank::Bank all = with_multistep(200, "ms-all"), part = with_multistep(20, "ms-part");
  EXPECT_EQ(all.distances.at("paper-l5"), b2.distances.at("paper-l5"));
  EXPECT_EQ(part.distances.at("paper"), b2.distances.at("paper"));
  EXPECT_GT((part.distances.at("paper-l5") - b2.distances.at("paper-l5")).cwiseAbs().maxCoeff(), 0.0);
  for (int i = 0; i < b.n(); ++i) EXPECT_EQ(part.candidates[i].returns, b.candidates[i].returns) << i;
  auto bad = tiny("rows-bad");
  bad.rows = {"paper", "paper-l7"};
  try {
    campaign::build_bank(bad);
    ADD_FAILURE() << "an unknown distance variant was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'paper-l7'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("paper-l20"), std::string::npos) << e.what();
  }
}

TEST(BankBuild, TinyBankIsCompleteAndResumesWithoutRecomputing) {
  nn::set_threads(1);
  clear_launcher();
  auto o = tiny("one");
  fs::remove_all(o.run.runs_dir + "/one");
  struct Cwd {  // the bank's provenance paths, all under root(), are stored relative to it
    fs::path was = fs::current_path();
    ~Cwd() { fs::current_path(was); }
  };
  const auto r = [&] {
    Cwd back;
    fs::current_path(root());
    return campaign::build_bank(o);
  }();
  EXPECT_EQ(r.computed, r.n);
  EXPECT_EQ(r.reused, 0);
  const bank::Bank b = bank::read_bank(r.bank_file);
  ASSERT_EQ(b.n(), 6);  // tiny: 2 seeds x 3 epochs
  EXPECT_EQ(b.task, "hopper");
  EXPECT_EQ(b.built_with.at("episodes"), "3");
  EXPECT_EQ(b.built_with.at("dataset").rfind("data/", 0), 0u) << b.built_with.at("dataset");
  EXPECT_EQ(b.built_with.at("manifest"), "runs/one/candidates/manifest.json");
  for (const auto& c : b.candidates) {
    EXPECT_EQ(c.returns.size(), 3u);
    EXPECT_GT(c.holdout_mse, 0.0);
    EXPECT_TRUE(c.successes.empty());  // hopper has no success rule
  }
  EXPECT_FALSE(b.has_successes());
  for (const auto& v : campaign::bank_row_variants()) EXPECT_TRUE(b.distances.count(v)) << v;
  for (const auto& v : campaign::bank_matrix_variants()) EXPECT_TRUE(b.distances.count(v)) << v;
  EXPECT_GT(b.distances.at("paper")(0, 1), 0.0);
  EXPECT_NE(b.distances.at("paper-alpha10")(0, 1), b.distances.at("paper")(0, 1));
  // The whole paper matrix under each candidate's policy, holding that candidate's row.
  ASSERT_EQ(b.policy_matrices.at("paper").size(), 6u);
  for (int i = 0; i < 6; ++i)
    for (int k = 0; k < 6; ++k)
      EXPECT_NEAR(b.policy_matrices.at("paper")[i](i, k), b.distances.at("paper")(i, k), 1e-5)
          << i << "," << k;
  EXPECT_GT((b.policy_matrices.at("paper")[0] - b.policy_matrices.at("paper")[1]).cwiseAbs().maxCoeff(), 0.0);

  // Again: nothing recomputed. One entry removed: exactly that one recomputed, same bank.
  const auto again = campaign::build_bank(o);
  EXPECT_EQ(again.computed, 0);
  EXPECT_EQ(again.reused, 6);
  fs::remove(r.work_dir + "/candidate-4.json");
  const auto one = campaign::build_bank(o);
  EXPECT_EQ(one.computed, 1);
  EXPECT_EQ(one.reused, 5);
  const bank::Bank b2 = bank::read_bank(one.bank_file);
  EXPECT_EQ(b2.candidates[4].returns, b.candidates[4].returns);
  EXPECT_EQ(b2.distances.at("paper"), b.distances.at("paper"));

  // An entry whose rows cover another number of candidates (one computed before
  // the manifest grew) is recomputed, never assembled.
  {
    const std::string p = r.work_dir + "/candidate-2.json";
    nlohmann::json j = nlohmann::json::parse(std::ifstream(p));
    j.at("rows").at("paper-l5").erase(j.at("rows").at("paper-l5").size() - 1);
    std::ofstream(p) << j.dump() << "\n";
  }
  const auto grown = campaign::build_bank(o);
  EXPECT_EQ(grown.computed, 1);
  EXPECT_EQ(grown.reused, 5);
  EXPECT_EQ(bank::read_bank(grown.bank_file).distances.at("paper-l5"), b.distances.at("paper-l5"));

  // Another work folder with the first one's policy cache: the same policies
  // (no MOPO training), hence the same returns.
  auto reuse = tiny("reuse");
  fs::remove_all(reuse.run.runs_dir + "/reuse");
  reuse.policies = o.run.runs_dir + "/one/policies";
  const auto before = std::distance(fs::directory_iterator(reuse.policies), fs::directory_iterator{});
  const bank::Bank b3 = bank::read_bank(campaign::build_bank(reuse).bank_file);
  EXPECT_EQ(std::distance(fs::directory_iterator(reuse.policies), fs::directory_iterator{}), before);
  for (const auto& f :
       fs::directory_iterator(reuse.run.runs_dir + "/reuse/policies"))  // only the fixed-policy ablation's
    EXPECT_EQ(f.path().filename().string(), "model-free.pt");
  for (int i = 0; i < b.n(); ++i) EXPECT_EQ(b3.candidates[i].returns, b.candidates[i].returns) << i;
}

TEST(BankBuild, PenBankStoresEachEpisodesSuccessUnderThePenRule) {
  // A task with a success rule: every entry records one 0/1 per stored
  // return, and the file keeps them (the door table's success rates).
  nn::set_threads(1);
  clear_launcher();
  auto o = tiny("pen");
  o.run.task = "pen";
  o.run.kind = "expert";
  fs::remove_all(o.run.runs_dir + "/pen");
  const bank::Bank b = bank::read_bank(campaign::build_bank(o).bank_file);
  EXPECT_EQ(b.task, "pen");
  ASSERT_TRUE(b.has_successes());
  for (const auto& c : b.candidates) {
    ASSERT_EQ(c.successes.size(), c.returns.size());
    for (int s : c.successes) EXPECT_TRUE(s == 0 || s == 1);
    // pen's rule needs the goal held on more than 20 of 100 steps, each with
    // the +60 bonuses (over 1,200), where any other step loses at most ~1.5
    // (and a drop 5 once): a success cannot come with a negative return.
    for (std::size_t k = 0; k < c.returns.size(); ++k)
      if (c.successes[k]) {
        EXPECT_GT(c.returns[k], 0.0) << k;
      }
  }
}

TEST(BankBuild, TwoRanksBuildTheSameBankAsOneProcess) {
  nn::set_threads(1);
  clear_launcher();
  auto single = tiny("single");
  fs::remove_all(single.run.runs_dir + "/single");
  const bank::Bank one = bank::read_bank(campaign::build_bank(single).bank_file);

  auto two = tiny("ranks");
  fs::remove_all(two.run.runs_dir + "/ranks");
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {  // rank 1 of 2, as mpirun would start it
    setenv("OMPI_COMM_WORLD_RANK", "1", 1);
    setenv("OMPI_COMM_WORLD_SIZE", "2", 1);
    int rc = 0;
    try {
      const auto r = campaign::build_bank(two);
      rc = r.bank_file.empty() ? r.computed
                               : 101;  // exit status: how many entries it computed (it writes no bank)
    } catch (...) {
      rc = 102;
    }
    _exit(rc);
  }
  setenv("OMPI_COMM_WORLD_RANK", "0", 1);
  setenv("OMPI_COMM_WORLD_SIZE", "2", 1);
  const auto r0 = campaign::build_bank(two);
  clear_launcher();
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  const int by_rank1 = WEXITSTATUS(status);
  ASSERT_LE(by_rank1, 6) << "rank 1 failed";
  EXPECT_EQ(r0.computed + by_rank1, r0.n);  // every entry computed exactly once, by one rank or the other
  const bank::Bank b = bank::read_bank(r0.bank_file);
  ASSERT_EQ(b.n(), one.n());
  for (int i = 0; i < b.n(); ++i) {
    EXPECT_EQ(b.candidates[i].returns, one.candidates[i].returns) << i;
    EXPECT_EQ(b.candidates[i].fqe, one.candidates[i].fqe) << i;
  }
  for (const auto& [v, d] : one.distances)
    EXPECT_LT((b.distances.at(v) - d).cwiseAbs().maxCoeff(), 1e-9) << v;
}

// --evaluation-seeds shared: episode k of every candidate has the seed that
// episode k of candidate 0 has in a per-candidate build (the same start state
// and policy noise), the bank records the mode, and entries of the other mode
// are re-evaluated (their episodes redone, their rows and FQE estimate kept),
// never mixed in.
TEST(BankBuild, SharedEvaluationSeedsGiveEveryCandidateTheSameEpisodes) {
  nn::set_threads(1);
  clear_launcher();
  auto o = tiny("shared-seeds");
  o.rows = {"paper"};
  fs::remove_all(o.run.runs_dir + "/shared-seeds");
  o.shared_evaluation_seeds = true;
  const auto shared_run = campaign::build_bank(o);
  const bank::Bank shared = bank::read_bank(shared_run.bank_file);
  EXPECT_EQ(shared.built_with.at("evaluation_seeds"), "shared");
  {  // mark one FQE estimate: a re-evaluation keeps the entry's estimate and rows, redoes its episodes
    const std::string p = shared_run.work_dir + "/candidate-1.json";
    nlohmann::json j = nlohmann::json::parse(std::ifstream(p));
    j.at("fqe") = 123.0;
    std::ofstream(p) << j.dump() << "\n";
  }
  o.shared_evaluation_seeds = false;
  const auto own_run = campaign::build_bank(o);
  EXPECT_EQ(own_run.computed, own_run.n)
      << "episodes of shared seeds are not reused by a per-candidate build";
  const bank::Bank own = bank::read_bank(own_run.bank_file);
  EXPECT_EQ(own.built_with.at("evaluation_seeds"), "per-candidate");
  EXPECT_EQ(own.candidates[1].fqe, 123.0) << "the re-evaluated entry kept its FQE estimate";
  EXPECT_EQ(own.distances.at("paper"), shared.distances.at("paper"));
  ASSERT_EQ(shared.n(), own.n());
  EXPECT_EQ(shared.candidates[0].returns, own.candidates[0].returns);  // candidate 0's seeds in both modes
  int differ = 0;
  for (int i = 1; i < own.n(); ++i) differ += shared.candidates[i].returns != own.candidates[i].returns;
  EXPECT_GT(differ, 0) << "per-candidate seeds give the other candidates other episodes";
}
