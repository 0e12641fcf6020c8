#include "campaign/bank_build.hpp"

#include <signal.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>

#include "bank/bank.hpp"
#include "core/claim.hpp"
#include "core/error.hpp"
#include "core/files.hpp"
#include "core/log.hpp"
#include "core/process.hpp"
#include "core/progress.hpp"
#include "core/rng.hpp"
#include "distance/model_distance.hpp"
#include "distance/variants.hpp"
#include "envs/task.hpp"
#include "loop/policy_cache.hpp"
#include "loop/run_setup.hpp"
#include "nn/layers.hpp"
#include "rl/fqe.hpp"
#include "rl/policy_learner.hpp"

#ifndef BOMS_CODE_VERSION
#define BOMS_CODE_VERSION "unknown"
#endif

namespace boms::campaign {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using RowVariant = distance::DistanceVariant;

// The per-candidate variants (rows under each candidate's own policy) `names`
// asks for, all when empty; an unknown or a matrix-only name is an InputError.
std::vector<RowVariant> chosen_variants(const std::vector<std::string>& names) {
  std::vector<RowVariant> out;
  const auto own = distance::DistanceVariant::Source::own_policy;
  if (names.empty()) {
    for (const auto& v : distance::distance_variants())
      if (v.source == own) out.push_back(v);
    return out;
  }
  for (const auto& n : names) {
    const RowVariant& v = distance::distance_variant(n, "bank build --rows");
    if (v.source != own)
      throw InputError(
          "bank build --rows",
          "a per-candidate distance variant among " + envs::name_list(distance::distance_variant_names(own)),
          "'" + n + "' (a matrix every bank holds)");
    if (std::none_of(out.begin(), out.end(), [&](const RowVariant& x) { return x.name == n; }))
      out.push_back(v);
  }
  return out;
}

// The variant whose whole matrix under each policy a bank stores (policy_matrices).
constexpr const char* kMatrixVariant = "paper";

std::string entry_path(const std::string& work, int i) {
  return work + "/candidate-" + std::to_string(i) + ".json";
}

// What an entry's evaluation must have been: how many episodes, and whether
// their seeds are shared by every candidate (common random numbers).
struct Episodes {
  int n = 50;
  bool shared = false;
  const char* seeds() const { return shared ? "shared" : "per-candidate"; }
};

// The entry of candidate i if it was computed for this candidate and this
// policy (the same run folder built with another learner, settings or seeds
// mode is recomputed: the policy file's name holds the learner's settings),
// with every row it holds sized for this set (a row of a set of another size,
// a manifest that grew since, is never assembled), whatever its evaluation.
// Torn or foreign files count as absent.
std::optional<json> candidate_entry(const loop::RunContext& c, const std::string& work, int i) {
  const std::string p = entry_path(work, i);
  if (!fs::exists(p)) return std::nullopt;
  try {
    json j = json::parse(std::ifstream(p));
    if (j.at("hash").get<std::string>() != c.set.candidates[i].hash) return std::nullopt;
    if (j.at("policy").get<std::string>() != c.cache->path(i)) return std::nullopt;
    if (!j.at("returns").is_array()) return std::nullopt;
    for (const auto& [name, row] : j.at("rows").items())
      if (row.size() != static_cast<std::size_t>(c.n())) return std::nullopt;
    return j;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

// Whether an entry's evaluation is this many episodes with these seeds
// (entries of builds before the option have per-candidate seeds).
bool evaluated_as(const json& j, const Episodes& episodes) {
  return j.at("returns").size() == static_cast<std::size_t>(episodes.n) &&
         j.value("evaluation_seeds", std::string("per-candidate")) == episodes.seeds();
}

// candidate_entry with this evaluation.
std::optional<json> entry_of(const loop::RunContext& c, const std::string& work, int i,
                             const Episodes& episodes) {
  auto j = candidate_entry(c, work, i);
  if (j && !evaluated_as(*j, episodes)) return std::nullopt;
  return j;
}

// Whether an entry's rows and FQE estimate asked a planner at states without
// their previous actions (entries of 0.3.0 development builds, which planned
// every such state from a previous action of 0): only its episodes hold.
bool stale_queries(const loop::RunContext& c, const json& j) {
  return c.cache->learner().method() == "planner" && j.value("previous_actions", std::string()) != "data";
}

// An entry holding every chosen variant's row.
bool entry_done(const loop::RunContext& c, const std::string& work, int i, const Episodes& episodes,
                const std::vector<RowVariant>& variants) {
  const auto j = entry_of(c, work, i, episodes);
  if (!j || stale_queries(c, *j)) return false;
  for (const auto& v : variants)
    if (!j->at("rows").contains(v.name)) return false;
  return true;
}

// The paper variant's whole matrix under this policy (the same samples as its
// row), for replays of the authors' preset, which uses the first pick's matrix.
json policy_matrices(const loop::RunContext& c, const rl::PolicyPtr& policy, std::uint64_t rseed,
                     const std::vector<RowVariant>& variants) {
  json out = json::object();
  for (const auto& v : variants) {
    if (v.name != kMatrixVariant) continue;
    distance::DistanceConfig cfg = c.rows->config();
    cfg.kind = v.config.kind;
    cfg.alpha = v.config.alpha;
    cfg.rollout_length = v.config.rollout_length;
    const Eigen::MatrixXd m = c.rows->matrix(policy, rseed, cfg);
    json rows = json::array();
    for (int a = 0; a < m.rows(); ++a) {
      std::vector<double> r(m.cols());
      for (int b = 0; b < m.cols(); ++b) r[b] = m(a, b);
      rows.push_back(r);
    }
    out[v.name] = rows;
  }
  return out;
}

// An entry's matrix under its policy, when it holds one (entries of earlier versions do not).
std::optional<Eigen::MatrixXd> entry_matrix(const json& j, int n) {
  if (!j.contains("matrices") || !j.at("matrices").contains(kMatrixVariant)) return std::nullopt;
  const json& m = j.at("matrices").at(kMatrixVariant);
  Eigen::MatrixXd d(n, n);
  for (int a = 0; a < n; ++a)
    for (int k = 0; k < n; ++k) d(a, k) = m.at(a).at(k).get<double>();
  return d;
}

// Candidate i's entry: its policy's evaluation episodes, FQE estimate and
// rows. An entry of the same policy that lacks some of the chosen variants
// keeps its episodes, estimate and rows and gets only the missing rows (a
// bank built with --rows paper,rms first, its multi-step rows later).
void compute_entry(loop::RunContext& c, const std::string& work, int i, const Episodes& episodes, int worker,
                   const std::vector<RowVariant>& variants) {
  auto policy = c.cache->get_or_train(i);
  // An entry of this candidate and policy keeps its FQE estimate, rows and
  // matrices; only an evaluation of another length or seeds mode is redone
  // (a bank re-evaluated with shared seeds recomputes its episodes only).
  json j = candidate_entry(c, work, i)
               .value_or(json{{"hash", c.set.candidates[i].hash},
                              {"policy", c.cache->path(i)},
                              {"holdout_mse", c.set.candidates[i].holdout_mse},
                              {"rows", json::object()}});
  if (stale_queries(c, j)) {  // keeps the episodes; the rows, matrices and estimate are asked again
    if (j.contains("returns"))
      spdlog::info(
          "candidate {}: its rows and FQE estimate asked the planner with a previous action of 0; "
          "keeping its episodes, asking again with the data's",
          i);
    j["rows"] = json::object();
    j.erase("matrices");
    j.erase("fqe");
  }
  j["previous_actions"] = "data";  // rows and FQE ask the policy with each state's previous action
  if (!j.contains("returns") || !evaluated_as(j, episodes)) {
    loop::OnlineEvaluator ev(*c.spec, episodes.n, c.options.seed);
    const auto online = ev.evaluate(
        policy, core::evaluation_block::bank + (episodes.shared ? 0 : static_cast<std::uint64_t>(i)));
    j["returns"] = online.returns;
    j.erase("evaluation_seeds");
    if (episodes.shared) j["evaluation_seeds"] = episodes.seeds();
    j.erase("successes");
    if (!online.successes.empty())
      j["successes"] = online.successes;  // tasks with a success rule (pen, door)
  }
  if (!j.contains("fqe"))
    j["fqe"] =
        rl::fqe_estimate(c.q, policy, c.profile.fqe, c.options.seed, c.profile.planner.fqe_rows).estimate;
  const std::uint64_t rseed =
      core::stream_seed(c.options.seed, core::streams::bank_row, static_cast<std::uint64_t>(i));
  for (const auto& v : variants) {
    if (j["rows"].contains(v.name)) continue;
    distance::DistanceConfig cfg = c.rows->config();
    cfg.kind = v.config.kind;
    cfg.alpha = v.config.alpha;
    cfg.rollout_length = v.config.rollout_length;
    const Eigen::VectorXd r = c.rows->row(i, policy, rseed, cfg);
    j["rows"][v.name] = std::vector<double>(r.data(), r.data() + r.size());
  }
  if (!j.contains("matrices")) {
    const json matrices = policy_matrices(c, policy, rseed, variants);
    if (!matrices.empty()) j["matrices"] = matrices;
  }
  j["worker"] = worker;  // which worker or rank computed it last (not part of the bank)
  core::write_file_atomic(entry_path(work, i), j.dump() + "\n");
}

// The candidates a worker owns. With [run] policy_batch B > 1 the policies are
// trained in fixed chunks of B consecutive candidates (0..B-1, B..2B-1, ...),
// stacked (PolicyCache::train_batch_unless_claimed), and chunk k belongs to
// worker k mod `of`: a chunk's members do not depend on the number of workers
// or ranks, so neither do the policies (a stacked policy equals its single
// training only to float tolerance). With B = 1, candidate i belongs to worker
// i mod `of`.
int owner(int i, int batch, int of) { return (batch > 1 ? i / batch : i) % of; }

// This worker's pass: its share first, then any other unfinished candidate
// nobody holds. With policy_batch > 1 the share's policies are trained first,
// chunk by chunk.
int work_pass(loop::RunContext& c, const std::string& work, const Episodes& episodes, int worker, int of,
              const std::vector<RowVariant>& variants) {
  int computed = 0;
  const int batch = std::max(1, c.profile.policy_batch);
  std::vector<int> order;
  for (int i = 0; i < c.n(); ++i)
    if (owner(i, batch, of) == worker) order.push_back(i);
  for (int i = 0; i < c.n(); ++i)
    if (owner(i, batch, of) != worker) order.push_back(i);
  if (batch > 1) {
    for (int k = 0; k * batch < c.n(); ++k) {
      if (k % of != worker) continue;
      std::vector<int> chunk;
      for (int i = k * batch; i < std::min(c.n(), (k + 1) * batch); ++i)
        if (!entry_done(c, work, i, episodes, variants) && !c.cache->has(i))
          chunk.push_back(i);  // a chunk whose policies exist logs nothing
      if (chunk.empty()) continue;
      spdlog::info("worker {}: training the policies of candidates {}-{} together (chunk {} of {})", worker,
                   chunk.front(), chunk.back(), k + 1, (c.n() + batch - 1) / batch);
      c.cache->train_batch_unless_claimed(chunk);
    }
  }
  // Progress counts the entries finished by any worker since this pass began,
  // so its rate and ETA are those of all workers together.
  const auto missing = [&] {
    int m = 0;
    for (int i = 0; i < c.n(); ++i) m += entry_done(c, work, i, episodes, variants) ? 0 : 1;
    return m;
  };
  const int missing_at_start = missing();
  core::Progress pb("bank entries (worker " + std::to_string(worker) + "; all workers)", missing_at_start,
                    "entries");
  for (int i : order) {
    if (entry_done(c, work, i, episodes, variants)) continue;
    core::FileClaim claim(entry_path(work, i) + ".claim", /*wait=*/false);
    if (!claim.held() || entry_done(c, work, i, episodes, variants)) continue;
    compute_entry(c, work, i, episodes, worker, variants);
    ++computed;
    pb.note(std::to_string(computed) + " by this worker");
    pb.set(missing_at_start - missing());
  }
  pb.finish();
  return computed;
}

Eigen::MatrixXd fixed_matrix(loop::RunContext& c, const std::string& policy) {
  c.options.distance_policy = policy;
  auto m = loop::fixed_policy_distances(c);
  c.options.distance_policy = "current";
  return *m;
}

bank::Bank assemble(loop::RunContext& c, const std::string& work, const BankBuildOptions& o) {
  bank::Bank b;
  b.dataset = o.run.dataset_file.empty() ? c.spec->name + "-" + c.options.kind
                                         : fs::path(o.run.dataset_file).stem().string();
  b.task = c.spec->name;
  b.kind = c.options.kind;
  // Paths as another machine reads them: relative to the working folder or "~/...".
  const std::string manifest =
      c.options.manifest.empty() ? c.dir + "/candidates/manifest.json" : c.options.manifest;
  b.built_with = {{"profile", c.profile.name},
                  {"profile_file", core::readable_path(c.profile.source)},
                  {"code_version", BOMS_CODE_VERSION},
                  {"command", o.command},
                  {"seed", std::to_string(c.options.seed)},
                  {"dataset", core::readable_path(c.dataset_path)},
                  {"manifest", core::readable_path(manifest)},
                  {"episodes", std::to_string(o.episodes)},
                  {"evaluation_seeds", o.shared_evaluation_seeds ? "shared" : "per-candidate"},
                  {"policy_method", c.cache->learner().method()},
                  {"policy_settings", c.cache->learner().settings()},
                  {"policy_seeds", loop::policy_seeds_name(c.cache->seeds())},
                  {"previous_actions", "data"}};
  b.d4rl_random = c.spec->d4rl_random_score;
  b.d4rl_expert = c.spec->d4rl_expert_score;
  const int n = c.n();
  const auto variants = chosen_variants(o.rows);
  if (!o.rows.empty()) {
    std::string names;
    for (const auto& v : variants) names += std::string(names.empty() ? "" : ",") + v.name;
    b.built_with["rows"] = names;
  }
  for (const auto& v : variants) b.distances[v.name] = Eigen::MatrixXd::Zero(n, n);
  std::vector<Eigen::MatrixXd> per_policy;  // kept only when every entry holds its matrix
  bool all_matrices = true;
  for (int i = 0; i < n; ++i) {
    json j = json::parse(std::ifstream(entry_path(work, i)));
    if (auto m = all_matrices ? entry_matrix(j, n) : std::nullopt)
      per_policy.push_back(std::move(*m));
    else
      all_matrices = false;  // an entry of an earlier version: no matrices for this bank
    bank::BankCandidate bc;
    bc.policy = fs::relative(j.at("policy").get<std::string>(), fs::absolute(o.out).parent_path()).string();
    bc.returns = j.at("returns").get<std::vector<double>>();
    bc.holdout_mse = j.at("holdout_mse").get<double>();
    bc.fqe = j.at("fqe").get<double>();
    if (j.contains("successes"))
      bc.successes = j.at("successes").get<std::vector<int>>();  // entries of older builds have none
    b.candidates.push_back(bc);
    for (const auto& v : variants) {
      const auto r = j.at("rows").at(v.name).get<std::vector<double>>();
      for (int k = 0; k < n; ++k) b.distances[v.name](i, k) = r[k];
    }
  }
  if (all_matrices && !per_policy.empty()) b.policy_matrices[kMatrixVariant] = std::move(per_policy);
  for (const auto& v : distance::distance_variants())
    if (v.source != distance::DistanceVariant::Source::own_policy)
      b.distances[v.name] = fixed_matrix(c, v.policy);
  return b;
}

int env_int(const char* name) {
  const char* v = std::getenv(name);
  if (!v || !*v) return -1;
  char* end = nullptr;
  const long x = std::strtol(v, &end, 10);
  return (end && *end == '\0' && x >= 0 && x < 1000000) ? static_cast<int>(x) : -1;
}

// The local workers 1..W-1 of `boms bank build --workers W`. Should worker 0
// fail (an exception leaves build_bank), they are stopped, not left running.
struct LocalWorkers {
  std::vector<int> pids;
  void start(int workers, const std::function<std::vector<std::string>(int)>& command) {
    for (int k = 1; k < workers; ++k) {
      const int pid = core::spawn_process(command(k), /*quiet=*/true);
      if (pid < 0)
        spdlog::warn("could not start local bank worker {}; continuing with fewer", k);
      else
        pids.push_back(pid);
    }
  }
  void wait() {
    for (int pid : pids)
      if (const int rc = core::wait_process(pid); rc != 0)
        spdlog::warn("a local bank worker exited with status {}", rc);
    pids.clear();
  }
  ~LocalWorkers() {
    for (int pid : pids) ::kill(pid, SIGTERM);
    for (int pid : pids) core::wait_process(pid);
  }
};

}  // namespace

std::vector<std::string> bank_row_variants() {
  return distance::distance_variant_names(distance::DistanceVariant::Source::own_policy);
}
std::vector<std::string> bank_matrix_variants() {
  std::vector<std::string> v;
  for (const auto& d : distance::distance_variants())
    if (d.source != distance::DistanceVariant::Source::own_policy) v.push_back(d.name);
  return v;
}

std::pair<int, int> launcher_rank() {
  for (auto [r, s] : {std::pair{"OMPI_COMM_WORLD_RANK", "OMPI_COMM_WORLD_SIZE"},
                      std::pair{"PMI_RANK", "PMI_SIZE"}, std::pair{"SLURM_PROCID", "SLURM_NTASKS"}}) {
    const int rank = env_int(r), size = env_int(s);
    if (rank >= 0 && size >= 1 && rank < size) return {rank, size};
  }
  return {0, 1};
}

BankBuildReport build_bank(const BankBuildOptions& in,
                           const std::function<std::vector<std::string>(int)>& worker_command) {
  BankBuildOptions o = in;
  require(o.episodes >= 1, "--episodes", ">= 1", std::to_string(o.episodes));
  require(o.of >= 1 && o.worker >= 0 && o.worker < o.of, "--worker/--of", "0 <= worker < of",
          std::to_string(o.worker) + " of " + std::to_string(o.of));
  const auto [rank, size] = launcher_rank();
  if (size > 1) {
    o.worker = rank;
    o.of = size;
  }
  o.run.resume = true;  // a bank build always continues its own folder
  o.run.baselines = false;
  o.run.oracle = false;
  o.run.distance_policy = "current";
  if (o.run.name.empty())
    o.run.name = "bank-" + o.run.task + "-" + o.run.kind + "-" + fs::path(o.run.profile).stem().string() +
                 "-s" + std::to_string(o.run.seed);
  const auto variants = chosen_variants(o.rows);  // checked before any work
  const Episodes ep{o.episodes, o.shared_evaluation_seeds};
  // Every worker (a launcher's ranks, or local workers 1..W-1, started here)
  // begins with the dataset and the candidates: the dataset is made once (the
  // others wait on its claim), and W workers train W of the seeds' ensembles
  // at once (one claim per seed), so no worker waits for worker 0 to do all.
  LocalWorkers children;
  if (size == 1 && o.of == 1 && o.workers > 1 && worker_command) children.start(o.workers, worker_command);
  auto c = loop::prepare_run(o.run);  // the dataset and the candidates (trained once, resumable per seed)
  if (!o.policies.empty())
    c->cache = std::make_unique<loop::PolicyCache>(o.policies, c->set, c->q,
                                                   loop::learner_for(c->profile, *c->spec, o.run.kind),
                                                   o.run.seed, c->profile.policy_seeds);
  fs::create_directories(c->dir + "/bank");
  if (o.out.empty())
    o.out = "results/banks/" + c->spec->name + "-" + o.run.kind + "-" + c->profile.name + ".json";
  BankBuildReport rep;
  rep.n = c->n();
  rep.work_dir = c->dir + "/bank";
  fs::create_directories(rep.work_dir);
  for (int i = 0; i < c->n(); ++i) rep.reused += entry_done(*c, rep.work_dir, i, ep, variants) ? 1 : 0;

  const int of = children.pids.empty() ? o.of : static_cast<int>(children.pids.size()) + 1;
  rep.computed = work_pass(*c, rep.work_dir, ep, o.worker, of, variants);
  children.wait();
  if (o.worker != 0) return rep;

  // Worker 0 completes what is left (a worker that died released its claims), then assembles.
  for (int i = 0; i < c->n(); ++i) {
    if (entry_done(*c, rep.work_dir, i, ep, variants)) continue;
    core::FileClaim claim(entry_path(rep.work_dir, i) + ".claim", /*wait=*/true);
    if (entry_done(*c, rep.work_dir, i, ep, variants)) continue;
    compute_entry(*c, rep.work_dir, i, ep, 0, variants);
    ++rep.computed;
  }
  fs::create_directories(fs::absolute(o.out).parent_path());
  bank::write_bank(o.out, assemble(*c, rep.work_dir, o));
  rep.bank_file = o.out;
  spdlog::info("bank {}: {} candidates ({} computed here, {} found finished)", o.out, rep.n, rep.computed,
               rep.reused);
  return rep;
}

}  // namespace boms::campaign
