// `boms bank build TASK-KIND`: a benchmark bank from a candidate set
// (campaign/bank_build.hpp), in parallel over local processes or MPI ranks.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <thread>

#include "campaign/bank_build.hpp"
#include "cli_common.hpp"
#include "core/error.hpp"
#include "core/files.hpp"
#include "data/paths.hpp"
#include "envs/task.hpp"
#include "loop/profile.hpp"

namespace boms::cli {

namespace {

struct BankCli {
  std::string dataset_name;
  std::string evaluation_seeds = "per-candidate";
  campaign::BankBuildOptions o;
};

void add_bank_build_options(CLI::App* b, BankCli& c) {
  b->add_option("dataset", c.dataset_name, "TASK-KIND, e.g. hopper-medium")->required();
  b->add_option("--profile", c.o.run.profile,
                "Profile (sizes, the policy learner, FQE): " + envs::name_list(loop::profile_names()) +
                    ", or a .toml path")
      ->capture_default_str();
  b->add_option("--episodes", c.o.episodes, "Evaluation episodes stored per candidate")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  b->add_option(
       "--evaluation-seeds", c.evaluation_seeds,
       "per-candidate (each candidate's episodes have their own seeds) or shared (episode k of every "
       "candidate has the same start state and policy noise: common random numbers)")
      ->check(CLI::IsMember({"per-candidate", "shared"}))
      ->capture_default_str();
  b->add_option("--workers", c.o.workers,
                "Local processes (default: one per core; ignored under mpirun/srun)")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  b->add_option("--out", c.o.out, "Bank file (default results/banks/TASK-KIND-PROFILE.json)");
  b->add_option("--dataset-file", c.o.run.dataset_file, "Use this D4RL .hdf5 instead of making the dataset");
  b->add_option("--candidates", c.o.run.manifest,
                "Use this candidate manifest instead of training candidates");
  b->add_option("--policies", c.o.policies,
                "Policy cache to use, e.g. runs/NAME/policies of a run with the same "
                "profile and seed (its policies are reused, missing ones trained there)");
  b->add_option("--name", c.o.run.name,
                "Work folder name under runs/ (default bank-TASK-KIND-PROFILE-sSEED)");
  b->add_option("--rows", c.o.rows,
                "Per-candidate distance variants to compute, comma-separated (default: all; "
                "the multi-step ones query the policy at every step in every model, costly for a planner)")
      ->delimiter(',');
  b->add_option("--data-dir", c.o.run.data_dir, "Dataset cache folder");
  b->add_option("--runs-dir", c.o.run.runs_dir, "Runs folder")->capture_default_str();
  b->add_option("--worker", c.o.worker, "(internal) this process's worker index")->group("");
  b->add_option("--of", c.o.of, "(internal) the number of workers")->group("");
}

std::string joined_rows(const std::vector<std::string>& rows) {
  std::string r;
  for (const auto& x : rows) r += (r.empty() ? "" : ",") + x;
  return r;
}

// The command line recorded in the bank (paths as another machine reads them).
std::string bank_command(const BankCli& c) {
  std::string cmd = "boms --seed " + std::to_string(c.o.run.seed) + " bank build " + c.dataset_name +
                    " --profile " + core::readable_path(c.o.run.profile) + " --episodes " +
                    std::to_string(c.o.episodes);
  for (auto [flag, v] :
       {std::pair{" --candidates ", &c.o.run.manifest}, std::pair{" --dataset-file ", &c.o.run.dataset_file},
        std::pair{" --name ", &c.o.run.name}, std::pair{" --out ", &c.o.out},
        std::pair{" --policies ", &c.o.policies}})
    if (!v->empty()) cmd += flag + core::readable_path(*v);
  if (!c.o.rows.empty()) cmd += " --rows " + joined_rows(c.o.rows);
  if (c.o.shared_evaluation_seeds) cmd += " --evaluation-seeds shared";
  return cmd;
}

// The command line of local worker k.
std::vector<std::string> worker_argv(const BankCli& c, const std::string& device, const std::string& exe,
                                     int k) {
  std::vector<std::string> a = {exe,
                                "--seed",
                                std::to_string(c.o.run.seed),
                                "--threads",
                                "1",
                                "--quiet",
                                "bank",
                                "build",
                                c.dataset_name,
                                "--profile",
                                c.o.run.profile,
                                "--episodes",
                                std::to_string(c.o.episodes),
                                "--runs-dir",
                                c.o.run.runs_dir,
                                "--worker",
                                std::to_string(k),
                                "--of",
                                std::to_string(c.o.workers)};
  if (!device.empty()) a.insert(a.begin() + 1, {"--device", device});
  if (!c.o.rows.empty()) a.insert(a.end(), {"--rows", joined_rows(c.o.rows)});
  if (c.o.shared_evaluation_seeds) a.insert(a.end(), {"--evaluation-seeds", "shared"});
  for (auto [flag, v] : {std::pair{"--dataset-file", &c.o.run.dataset_file},
                         std::pair{"--candidates", &c.o.run.manifest}, std::pair{"--name", &c.o.run.name},
                         std::pair{"--data-dir", &c.o.run.data_dir}, std::pair{"--policies", &c.o.policies}})
    if (!v->empty()) a.insert(a.end(), {flag, *v});
  return a;
}

}  // namespace

void register_bank(CLI::App& app, const GlobalOptions& g) {
  auto c = std::make_shared<BankCli>();
  c->o.workers = std::max(1u, std::thread::hardware_concurrency());
  auto* bank = app.add_subcommand(
      "bank", "Benchmark banks: every candidate's returns, baselines' scores and distances");
  bank->require_subcommand(1);
  auto* b = bank->add_subcommand("build",
                                 "Build (or resume) the bank of TASK-KIND: one entry per candidate, then "
                                 "results/banks/TASK-KIND-PROFILE.json");
  add_bank_build_options(b, *c);
  b->callback([c, &g] {
    const auto n = data::parse_dataset_name(c->dataset_name);
    c->o.run.task = n.task;
    c->o.run.kind = n.kind;
    c->o.run.seed = g.seed;
    c->o.shared_evaluation_seeds = c->evaluation_seeds == "shared";
    c->o.command = bank_command(*c);
    const std::string exe = std::filesystem::read_symlink("/proc/self/exe").string();
    const auto r =
        campaign::build_bank(c->o, [c, exe, &g](int k) { return worker_argv(*c, g.device, exe, k); });
    std::printf("bank %s: %d candidates, %d computed by this process, %d already finished (work folder %s)\n",
                r.bank_file.empty() ? "(worker)" : r.bank_file.c_str(), r.n, r.computed, r.reused,
                r.work_dir.c_str());
  });
}

}  // namespace boms::cli
