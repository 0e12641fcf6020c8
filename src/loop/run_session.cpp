#include "loop/run_session.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/files.hpp"
#include "core/log.hpp"
#include "core/progress.hpp"
#include "dynamics/manifest.hpp"
#include "session/distance_file.hpp"
#include "session/session.hpp"

namespace boms::loop {

namespace fs = std::filesystem;
using nlohmann::json;
using session::Journal;
using session::Session;

namespace {

std::string absolute(const std::string& p) { return fs::absolute(p).lexically_normal().string(); }

session::SessionSpec run_session_spec(const RunContext& c, const std::optional<Eigen::MatrixXd>& full) {
  session::SessionSpec spec;
  spec.n = c.n();
  spec.preset = "paper";  // the profile's [select] table is over `paper`, as load_profile reads it
  spec.config = c.profile.select;
  spec.seed = c.options.seed;
  const std::string manifest =
      c.options.manifest.empty() ? c.dir + "/candidates/manifest.json" : c.options.manifest;
  spec.provenance = {{"run", absolute(c.dir)},
                     {"manifest", absolute(manifest)},
                     {"manifest_hash", dynamics::file_hash(manifest)},
                     {"task", c.spec->name},
                     {"kind", c.options.kind},
                     {"dataset", absolute(c.dataset_path)},
                     {"dataset_transitions", c.raw.size()},
                     {"profile", absolute(c.profile.source)},
                     {"policies", absolute(c.dir + "/policies")},
                     {"distance_policy", c.options.distance_policy},
                     {"distances", full ? "file" : "model"}};
  // The offline score as a GP covariate ([select] score_prior > 0): minus the
  // holdout MSE, known for every candidate before any evaluation
  // (check_run_select refused score = "fqe" before anything was trained).
  if (c.profile.select.score_prior > 0) spec.scores = c.set.validation_scores();
  if (full) {
    spec.distances_text =
        session::format_matrix(*full, "boms run --distance-policy " + c.options.distance_policy);
    spec.distances = session::parse_distances(spec.distances_text, "the fixed-policy matrix", c.n());
  }
  return spec;
}

// The posterior after a tell, for its note and the iterations view.
json posterior_note(select::BomsSelector& sel, int c) {
  auto post = sel.posterior();
  auto rec = sel.recommend();
  int argmax_mu = 0;
  post.mean.maxCoeff(&argmax_mu);
  return {{"posterior",
           {{"mean", post.mean[c]},
            {"sd", post.sd[c]},
            {"argmax_mean", argmax_mu},
            {"max_mean", post.mean.maxCoeff()},
            {"max_sd", post.sd.maxCoeff()}}},
          {"recommended", rec.candidate},
          {"recommended_observed_mean", rec.observed_mean}};
}

}  // namespace

namespace {

// A run folder of an older boms (iterations.jsonl, no session): its records
// become the session's asks and tells, as its own resume replayed them.
void import_old_log(const RunContext& c, const std::string& path) {
  std::ifstream f(path);
  auto s = Session::open(c.session_dir(), Journal::Mode::write);
  int n = 0;
  for (std::string line; std::getline(f, line);) {
    ++n;
    if (line.empty()) continue;
    json r;
    try {
      r = json::parse(line);
    } catch (const json::exception&) {
      if (f.peek() == EOF) break;  // a torn last line: dropped, as the old resume did
      throw InputError(path + ":" + std::to_string(n), "a JSON record per line", "unparsable text");
    }
    session::TellInput in;
    in.candidate = r.at("candidate").get<int>();
    if (const int asked = s.next(); asked != in.candidate) {
      spdlog::warn("{}:{}: the selector now asks {} where the record has {}; using the record", path, n,
                   asked, in.candidate);
      s.selector().restore_pending(in.candidate);
    }
    in.evaluation = select::Evaluation::from_returns(r.at("returns").get<std::vector<double>>());
    in.transitions = r.at("transitions").get<std::int64_t>();
    in.id = "run-t" + std::to_string(r.at("t").get<int>());
    if (s.needs_row(in.candidate)) {
      const auto row = r.at("row").get<std::vector<double>>();
      require(static_cast<int>(row.size()) == c.n(), path + ":" + std::to_string(n) + ": row",
              std::to_string(c.n()) + " distances", std::to_string(row.size()));
      in.row = Eigen::Map<const Eigen::VectorXd>(row.data(), c.n());
    }
    in.note = {{"t", r.at("t")}, {"seconds", r.value("seconds", 0.0)}, {"imported_from", "iterations.jsonl"}};
    in.annotate = [cand = in.candidate](select::BomsSelector& sel) { return posterior_note(sel, cand); };
    s.tell(in);
  }
  spdlog::info("{}: {} iterations of an older boms imported into {}", path, s.selector().n_tells(),
               c.session_dir());
}

}  // namespace

void check_run_select(const Profile& p) {
  if (p.select.score_prior > 0)
    require_config(
        p.select.score == "validation", p.source + ": select.score",
        "\"validation\" in `boms run` (minus the holdout MSE, known for every candidate); FQE needs every "
        "candidate's policy: use it in a bank replay (`boms bench --bank`) or `boms select init --scores`",
        "'" + p.select.score + "'");
}

int open_run_session(RunContext& c, const std::optional<Eigen::MatrixXd>& full) {
  if (!fs::exists(c.session_dir() + "/" + Session::kJournal)) {
    Session::create(c.session_dir(), run_session_spec(c, full));
    if (fs::exists(c.dir + "/iterations.jsonl")) import_old_log(c, c.dir + "/iterations.jsonl");
  }
  auto s = Session::open(c.session_dir(), Journal::Mode::read);
  require(s.n() == c.n(), c.session_dir(), std::to_string(c.n()) + " candidates (this run's)",
          std::to_string(s.n()));
  const int tells = s.selector().n_tells();
  if (tells > 0) spdlog::info("resumed {} after iteration {}", c.dir, tells);
  return tells;
}

void run_iteration(RunContext& c) {
  auto ti = std::chrono::steady_clock::now();
  int cand = -1, t = 0;
  bool need_row = false;
  {
    auto s = Session::open(c.session_dir(), Journal::Mode::write);
    cand = s.next();
    t = s.selector().n_tells() + 1;
    need_row = s.needs_row(cand);
  }
  auto tp = std::chrono::steady_clock::now();
  auto policy = c.cache->get_or_train(cand);
  c.report.seconds_policies += core::seconds_since(tp);
  auto te = std::chrono::steady_clock::now();
  OnlineResult res = c.evaluator->evaluate(policy, static_cast<std::uint64_t>(t));
  c.report.seconds_evaluation += core::seconds_since(te);
  session::TellInput in;
  in.candidate = cand;
  in.evaluation = select::Evaluation::from_returns(res.returns);
  in.transitions = res.transitions;
  in.id = "run-t" + std::to_string(t);
  if (need_row) {
    auto td = std::chrono::steady_clock::now();
    in.row = c.rows->iteration_row(cand, policy, static_cast<std::uint64_t>(t));
    c.report.seconds_distance += core::seconds_since(td);
  }
  in.note = {{"t", t}, {"seconds", core::seconds_since(ti)}};
  if (!res.successes.empty()) in.note["successes"] = res.successes;  // per episode (pen, door)
  in.annotate = [cand](select::BomsSelector& sel) { return posterior_note(sel, cand); };
  double best = 0;
  {
    auto s = Session::open(c.session_dir(), Journal::Mode::write);
    if (in.row && !s.needs_row(cand)) in.row.reset();  // another process told it meanwhile
    s.tell(in);
    best = s.selector().recommend().observed_mean;
  }
  write_iterations_view(c);
  char note[128];
  std::snprintf(note, sizeof note, "t=%d candidate %d return %.1f best %.1f", t, cand, in.evaluation.mean,
                best);
  spdlog::info("{}", note);
}

void write_iterations_view(const RunContext& c) {
  auto s = Session::open(c.session_dir(), Journal::Mode::read);
  auto& gp = s.selector().gp();
  std::int64_t budget = 0;
  std::string text;
  int t = 0;
  for (const json& r : s.tells()) {
    ++t;
    const int cand = r.at("candidate").get<int>();
    auto e = r.contains("returns")
                 ? select::Evaluation::from_returns(r.at("returns").get<std::vector<double>>())
                 : select::Evaluation::from_mean_sem(r.at("mean").get<double>(), r.at("sem").get<double>());
    budget += r.at("transitions").get<std::int64_t>();
    json v = {{"candidate", cand},
              {"seed", c.set.candidates[cand].seed},
              {"epoch", c.set.candidates[cand].epoch},
              {"returns", e.returns},
              {"mean_return", e.mean},
              {"sem", e.sem.value_or(0.0)},
              {"transitions", r.at("transitions")},
              {"budget_transitions", budget},
              {"budget_percent", 100.0 * budget / c.raw.size()},
              {"id", r.at("id")}};
    if (r.contains("note")) v.update(r.at("note"));
    v["t"] = t;
    // The row the GP holds for the candidate (its first tell's, or the session's distance file's).
    const Eigen::VectorXd row = gp.raw_rows().row(gp.point_of(cand)).transpose();
    v["row"] = std::vector<double>(row.data(), row.data() + row.size());
    text += v.dump() + "\n";
  }
  const std::string path = c.dir + "/iterations.jsonl";
  core::write_file_atomic(path, text);
}

SessionResult session_result(const RunContext& c) {
  auto s = Session::open(c.session_dir(), Journal::Mode::read);
  SessionResult r{s.selector().recommend(), s.transitions(), s.selector().n_tells(),
                  std::numeric_limits<double>::quiet_NaN()};
  double wins = 0, episodes = 0;
  for (const json& rec : s.tells()) {
    if (rec.at("candidate").get<int>() != r.recommendation.candidate || !rec.contains("note") ||
        !rec.at("note").contains("successes"))
      continue;
    for (int x : rec.at("note").at("successes").get<std::vector<int>>()) wins += x, episodes += 1;
  }
  if (episodes > 0) r.recommended_success_rate = wins / episodes;
  return r;
}

}  // namespace boms::loop
