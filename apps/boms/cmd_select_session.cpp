// `boms select init|next|tell|status|best|repair`: BOMS as a crash-safe
// ask/tell service for evaluations done outside boms (session/session.hpp).
// Torch-free: what needs models (rows from candidates, policies to deploy)
// goes through cmd_select_models.hpp, which the light `boms` answers by
// handing the command to boms-full.
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_common.hpp"
#include "cmd_select_models.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "core/hash.hpp"
#include "core/rng.hpp"
#include "dynamics/manifest.hpp"
#include "select/presets.hpp"
#include "session/session.hpp"

namespace boms::cli {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using session::Journal;
using session::Session;

using core::read_text;

std::vector<double> parse_list(const std::string& s, const std::string& where) {
  std::vector<double> v;
  std::stringstream ss(s);
  std::string tok;
  while (std::getline(ss, tok, ',')) {
    std::size_t used = 0;
    double x = 0;
    // Decimal only (as distance files): std::stod would read "0x10" as 16, "inf" and "nan" too.
    const bool decimal = tok.find_first_not_of("0123456789+-.eE ") == std::string::npos;
    std::string word;
    for (char ch : tok)
      if (ch != ' ' && ch != '+' && ch != '-')
        word += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    if (word == "inf" || word == "infinity" || word == "nan")
      throw InputError(where + " entry " + std::to_string(v.size()), "a finite number", tok);
    try {
      if (decimal) x = std::stod(tok, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    while (used < tok.size() && tok[used] == ' ') ++used;
    if (tok.empty() || used != tok.size())
      throw InputError(where + " entry " + std::to_string(v.size()), "a number", "'" + tok + "'");
    if (!std::isfinite(x))
      throw InputError(where + " entry " + std::to_string(v.size()), "a finite number", tok);
    v.push_back(x);
  }
  if (v.empty()) throw InputError(where, "comma-separated numbers, e.g. 1012.5,998.1", "'" + s + "'");
  return v;
}

void print_json(const json& j) { std::printf("%s\n", j.dump(2).c_str()); }

struct InitOptions {
  std::string dir, manifest, distances, preset = "paper", config, profile = "quick", kind = "medium", scores;
  int n = 0;
  std::int64_t dataset_transitions = 0;
  std::optional<std::uint64_t> seed;
  bool json = false;
};

// N numbers separated by white space or commas; '#' starts a comment.
std::vector<double> parse_scores(const std::string& text, const std::string& file, int n) {
  std::vector<double> v;
  std::istringstream lines(text.rfind("\xEF\xBB\xBF", 0) == 0 ? text.substr(3)
                                                              : text);  // without a byte-order mark
  std::string line;
  int lineno = 0;
  while (std::getline(lines, line)) {
    ++lineno;
    if (auto h = line.find('#'); h != std::string::npos) line.resize(h);
    for (char& ch : line)
      if (ch == ',') ch = ' ';
    std::istringstream words(line);
    std::string w;
    while (words >> w) {
      std::size_t used = 0;
      double x = NAN;
      try {
        x = std::stod(w, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != w.size() || !std::isfinite(x))
        throw InputError(file + ":" + std::to_string(lineno), "a finite number", "'" + w + "'");
      v.push_back(x);
    }
  }
  if (static_cast<int>(v.size()) != n)
    throw InputError(file, std::to_string(n) + " scores (one per candidate)", std::to_string(v.size()));
  return v;
}

void run_init(const InitOptions& o, std::uint64_t global_seed) {
  require_utf8(o.dir, "select init: the session folder");
  session::SessionSpec spec;
  spec.preset = o.preset;
  spec.seed = o.seed ? *o.seed : global_seed;
  select::BomsConfig cfg = select::preset(o.preset);
  if (!o.config.empty()) {
    // errors name the file
    cfg = select::config_from_text(read_text(o.config, "a TOML file with a [select] table"), o.config,
                                   o.preset);
    spec.config = cfg;
    spec.provenance["config_file"] = fs::absolute(o.config).string();
  }
  if (!o.manifest.empty()) {
    auto set = dynamics::CandidateSet::load(o.manifest);
    // The validation covariate (preset tuned) comes free with a manifest:
    // minus each candidate's holdout MSE, as `boms run` uses it.
    if (o.scores.empty() && cfg.score_prior > 0 && cfg.score == "validation") {
      spec.scores = set.validation_scores();
      spec.provenance["scores_source"] = "minus the holdout MSE of each candidate in the manifest";
    }
    if (o.n && o.n != set.size())
      throw InputError("--n", std::to_string(set.size()) + " (the manifest's candidates) or nothing",
                       std::to_string(o.n));
    spec.n = set.size();
    spec.provenance["manifest"] = fs::absolute(o.manifest).string();
    spec.provenance["manifest_hash"] = dynamics::file_hash(o.manifest);
    spec.provenance["task"] = set.task;
    spec.provenance["dataset"] = set.dataset;
    spec.provenance["profile"] = o.profile;
    spec.provenance["kind"] = o.kind;
  } else if (o.n > 0) {
    spec.n = o.n;
  } else if (!o.distances.empty()) {
    spec.n = session::parse_distances(read_text(o.distances, "a distance file"), o.distances)
                 .n;  // N from the file
  } else {
    throw InputError("select init", "--candidates MANIFEST, --distances FILE or --n N", "none of them");
  }
  if (o.dataset_transitions > 0) spec.provenance["dataset_transitions"] = o.dataset_transitions;
  if (!o.scores.empty()) {
    spec.scores =
        parse_scores(read_text(o.scores, "a score file (one number per candidate)"), o.scores, spec.n);
    spec.provenance["scores_source"] = fs::absolute(o.scores).string();
  }
  if (!o.distances.empty()) {
    spec.distances_text = read_text(o.distances, "a distance file");
    spec.distances = session::parse_distances(spec.distances_text, o.distances, spec.n);
    spec.provenance["distances"] = "file";
    spec.provenance["distances_source"] = fs::absolute(o.distances).string();
  } else if (!o.manifest.empty()) {
    spec.provenance["distances"] = "model";  // rows from the models and each candidate's MOPO policy
    if (!fs::exists(spec.provenance["dataset"].get<std::string>()))
      throw InputError(o.manifest + ": dataset",
                       "the dataset the candidates were trained on (for distance rows)",
                       "'" + spec.provenance["dataset"].get<std::string>() + "' does not exist");
    check_model_profile(o.profile);
  } else {
    spec.provenance["distances"] = "tell";  // every first tell brings its row
  }
  Session::create(o.dir, spec);
  if (o.json) {
    print_json({{"session", o.dir},
                {"candidates", spec.n},
                {"distances", spec.provenance["distances"]},
                {"preset", spec.preset},
                {"seed", spec.seed}});
  } else {
    std::printf("session %s: %d candidates, preset %s, seed %llu, distances from %s\n", o.dir.c_str(), spec.n,
                spec.preset.c_str(), (unsigned long long)spec.seed,
                spec.provenance["distances"].get<std::string>().c_str());
    std::printf("next: boms select next %s\n", shell_quote(o.dir).c_str());
  }
}

json candidate_info(const Session& s, int c) {
  json j = {{"candidate", c}};
  const json& p = s.init().at("provenance");
  if (p.is_object() && p.contains("manifest")) {
    try {
      auto set = dynamics::CandidateSet::load(p.at("manifest").get<std::string>());
      if (c < set.size())
        j.update({{"seed", set.candidates[c].seed},
                  {"epoch", set.candidates[c].epoch},
                  {"file", set.path(c)},
                  {"holdout_mse", set.candidates[c].holdout_mse}});
    } catch (const Error&) {
    }
  }
  return j;
}

void run_next(const std::string& dir, bool want_policy, bool as_json, int batch) {
  auto s = Session::open(dir, Journal::Mode::write);
  const std::vector<int> cs = s.next_batch(batch);
  std::unique_ptr<ModelBackend> m;
  if (want_policy) {
    m = model_backend(s);
    if (!m)
      throw InputError("next --policy", "a session made from a manifest without --distances", "another kind");
  }
  json all = json::array();
  for (int c : cs) {
    json j = candidate_info(s, c);
    if (m) j["policy"] = m->policy_file(c);  // trained or loaded
    all.push_back(j);
  }
  if (as_json) {
    json j = all.front();
    j["tells_so_far"] = s.selector().n_tells();
    if (batch > 1) j["batch"] = all;
    return print_json(j);
  }
  for (const json& j : all) {
    const int c = j["candidate"].get<int>();
    std::printf("%d\n", c);
    if (j.contains("seed"))
      std::printf("# candidate %d: seed %d, epoch %d, %s\n", c, j["seed"].get<int>(), j["epoch"].get<int>(),
                  j["file"].get<std::string>().c_str());
    if (j.contains("policy")) std::printf("# policy: %s\n", j["policy"].get<std::string>().c_str());
  }
}

struct TellOptions {
  std::string dir, returns, row, id;
  int candidate = -1;
  std::optional<double> mean, sem;
  int episodes = 1;
  std::int64_t transitions = 0;
  bool json = false;
};

void run_tell(const TellOptions& o) {
  require_utf8(o.dir, "select tell: the session folder");
  session::TellInput in;
  in.candidate = o.candidate;
  if (!o.returns.empty() && (o.mean || o.sem)) throw InputError("tell", "--returns or --mean/--sem", "both");
  if (!o.returns.empty()) {
    in.evaluation = select::Evaluation::from_returns(parse_list(o.returns, "--returns"));
  } else if (o.mean && o.sem) {
    in.evaluation = select::Evaluation::from_mean_sem(*o.mean, *o.sem);
    in.evaluation.episodes = o.episodes;
  } else {
    throw InputError("tell", "--returns r1,r2,... or both --mean M and --sem S", "neither");
  }
  if (!o.id.empty()) {
    require_utf8(o.id, "select tell --id");
    in.id = o.id;
  }
  in.transitions = o.transitions;
  auto s = Session::open(o.dir, Journal::Mode::write);
  require(o.candidate >= 0 && o.candidate < s.n(), "--candidate",
          "an index in [0, " + std::to_string(s.n()) + ")", std::to_string(o.candidate));
  if (!o.row.empty()) {
    auto d = session::parse_distances(read_text(o.row, "a distance row file"), o.row, s.n());
    if (d.rows.count(o.candidate))
      in.row = d.rows.at(o.candidate);
    else
      throw InputError(o.row,
                       "a line '" + std::to_string(o.candidate) + ": d0 d1 ...' for the told candidate",
                       "no row for candidate " + std::to_string(o.candidate));
  } else if (s.needs_row(o.candidate)) {
    auto m = model_backend(s);
    if (!m)
      throw InputError("tell: candidate " + std::to_string(o.candidate),
                       "--row FILE (its distances d(M_i, .) to every candidate; first evaluation)", "none");
    in.row = m->row(o.candidate, static_cast<std::uint64_t>(s.selector().n_tells()));
  }
  auto told = s.tell(in);
  json j = {{"recorded", true},
            {"record", told.seq + 1},
            {"id", told.id},
            {"candidate", told.candidate},
            {"mean", in.evaluation.mean},
            {"tells", s.selector().n_tells()}};
  if (o.json) return print_json(j);
  std::printf("recorded evaluation %s of candidate %d (mean %.4g; %d tells in the session)\n",
              told.id.c_str(), told.candidate, in.evaluation.mean, s.selector().n_tells());
}

void run_status(const std::string& dir, bool best_only, bool as_json, int top) {
  auto s = Session::open(dir, Journal::Mode::read);
  json j = s.summary();
  if (best_only) {
    json b = j["best"].is_null() ? json{{"candidate", nullptr}} : j["best"];
    if (!j["best"].is_null()) b.update(candidate_info(s, j["best"]["candidate"].get<int>()));
    b["tells"] = j["tells"];
    b["episodes"] = j["episodes"];
    b["transitions"] = j["transitions"];
    if (as_json) return print_json(b);
    if (j["best"].is_null()) {
      std::printf("no evaluations yet\n");
      return;
    }
    std::printf("%d\n# observed mean %.4g, posterior mean %.4g (rule %s) after %d tells, %lld episodes\n",
                b["candidate"].get<int>(), b["observed_mean"].get<double>(),
                b["posterior_mean"].get<double>(), b["rule"].get<std::string>().c_str(),
                j["tells"].get<int>(), j["episodes"].get<long long>());
    return;
  }
  if (as_json) return print_json(j);
  std::printf("session %s: %d candidates, %d tells, %lld episodes, %lld transitions", dir.c_str(), s.n(),
              j["tells"].get<int>(), j["episodes"].get<long long>(), j["transitions"].get<long long>());
  if (j.contains("budget_percent_of_dataset"))
    std::printf(" (%.3f%% of the dataset)", j["budget_percent_of_dataset"].get<double>());
  std::printf("\n");
  if (j["pending_all"].size() == 1) {
    std::printf("asked, awaiting its evaluation: candidate %d\n", j["pending"].get<int>());
  } else if (j["pending_all"].size() > 1) {
    std::printf("handed out, awaiting their evaluations: candidates");
    for (const auto& c : j["pending_all"]) std::printf(" %d", c.get<int>());
    std::printf("\n");
  }
  if (j.contains("ignored_tail"))
    std::printf("warning: the journal's last record is ignored: %s\n",
                j["ignored_tail"].get<std::string>().c_str());
  if (j["best"].is_null()) {
    std::printf("no evaluations yet\n");
    return;
  }
  if (j.contains("kernel_clipped"))
    std::printf(
        "note: the kernel matrix of the evaluated candidates is not positive semidefinite (eigenvalue %.3g); "
        "the GP uses its nearest PSD matrix ([select] indefinite = \"clip\")\n",
        j["kernel_clipped"]["smallest_eigenvalue_removed"].get<double>());
  if (j.contains("negative_variances") && j["negative_variances"]["total"].get<long long>() > 0)
    std::printf(
        "note: %d unevaluated candidate(s) now, %lld over the session's posteriors, had a negative posterior "
        "variance (distance rows under different policies are inconsistent); handled by %s ([select] "
        "negative_variance)\n",
        j["negative_variances"]["now"].get<int>(), j["negative_variances"]["total"].get<long long>(),
        j["negative_variances"]["handled_by"].get<std::string>().c_str());
  std::printf("recommended: candidate %d (observed mean %.4g)\n\n", j["best"]["candidate"].get<int>(),
              j["best"]["observed_mean"].get<double>());
  std::vector<json> rows(j["posterior"].begin(), j["posterior"].end());
  std::stable_sort(rows.begin(), rows.end(), [](const json& a, const json& b) {
    return a["posterior_mean"].get<double>() > b["posterior_mean"].get<double>();
  });
  std::printf("%9s  %14s  %12s  %5s  %14s\n", "candidate", "posterior mean", "posterior sd", "tells",
              "observed mean");
  int unevaluated = 0;
  for (const auto& r : rows) {
    if (r["tells"].get<int>() == 0 && unevaluated++ >= top) continue;
    char obs[32] = "-";
    if (r.contains("observed_mean")) std::snprintf(obs, sizeof obs, "%.4g", r["observed_mean"].get<double>());
    std::printf("%9d  %14.4g  %12.4g  %5d  %14s\n", r["candidate"].get<int>(),
                r["posterior_mean"].get<double>(), r["posterior_sd"].get<double>(), r["tells"].get<int>(),
                obs);
  }
}

void run_repair(const std::string& dir, bool as_json) {
  const std::string path = (fs::path(dir) / Session::kJournal).string();
  auto r = session::repair_session(dir);
  if (as_json) {
    json bad = json::array();
    for (const auto& b : r.bad)
      bad.push_back({{"line", b.line}, {"offset", b.offset}, {"reason", b.reason}, {"moved_to", b.aside}});
    return print_json({{"session", dir},
                       {"bad", bad},
                       {"kept", r.kept},
                       {"renumbered", r.renumbered},
                       {"missing", r.missing}});
  }
  if (r.missing > 0)
    std::printf(
        "%s: %lld acknowledged record(s) are no longer in the file (its end was cut off); the session goes "
        "on "
        "from the %lld kept. Re-tell the evaluations they held.\n",
        path.c_str(), (long long)r.missing, (long long)r.kept);
  if (r.bad.empty() && r.renumbered == 0) {
    if (r.missing > 0) return;
    std::printf("%s: all %lld records intact, nothing to repair\n", path.c_str(), (long long)r.kept);
    return;
  }
  if (r.bad.empty()) {
    std::printf(
        "%s: every record intact, %lld kept; %lld renumbered after a gap (a record before them is missing: "
        "re-tell any evaluation it held)\n",
        path.c_str(), (long long)r.kept, (long long)r.renumbered);
    return;
  }
  for (const auto& b : r.bad)
    std::printf("line %lld (byte %lld): %s -> moved to %s\n", (long long)b.line, (long long)b.offset,
                b.reason.c_str(), b.aside.c_str());
  std::printf(
      "%s: %zu bad record(s) moved aside, %lld kept (%lld renumbered). Re-tell any evaluation the moved "
      "records held.\n",
      path.c_str(), r.bad.size(), (long long)r.kept, (long long)r.renumbered);
}

}  // namespace

namespace {
void register_init(CLI::App* sel, const GlobalOptions& g) {
  auto io = std::make_shared<InitOptions>();
  auto* init = sel->add_subcommand("init", "Start a crash-safe ask/tell session in folder SESSION");
  init->add_option("session", io->dir, "Session folder (created)")->required();
  init->add_option("--candidates", io->manifest,
                   "Candidate manifest (N and, without --distances, model distances)");
  init->add_option("--n", io->n, "Number of candidates (without a manifest)")->check(CLI::Range(1, 100000));
  init->add_option("--distances", io->distances, "Distance file: an N x N matrix or rows 'i: d0 d1 ...'");
  init->add_option("--preset", io->preset, "BOMS preset")
      ->check(CLI::IsMember(select::preset_names()))
      ->capture_default_str();
  init->add_option("--config", io->config, "TOML file with a [select] table (over --preset)");
  init->add_option("--seed", io->seed, "Seed of the selector (default: the global --seed)")
      ->check(CLI::NonNegativeNumber);
  init->add_option(
      "--scores", io->scores,
      "Offline score of every candidate (N numbers, larger is better), for a preset or [select] table "
      "with score_prior > 0 (preset tuned: minus the holdout MSE; with --candidates it is read from the "
      "manifest)");
  init->add_option("--profile", io->profile, "Profile for MOPO policies (model distances)")
      ->capture_default_str();
  init->add_option("--kind", io->kind, "Dataset kind, for MOPO's (h, lambda)")->capture_default_str();
  init->add_option("--dataset-transitions", io->dataset_transitions,
                   "Offline dataset size, to report the budget in %")
      ->check(CLI::Range(std::int64_t(1), std::int64_t(1) << 50));
  init->add_flag("--json", io->json, "Machine-readable output");
  init->callback([io, &g] { run_init(*io, g.seed); });
}
}  // namespace

void register_select_session(CLI::App* sel, const GlobalOptions& g) {
  register_init(sel, g);

  auto nd = std::make_shared<std::string>();
  auto np = std::make_shared<bool>(false);
  auto nj = std::make_shared<bool>(false);
  auto* next = sel->add_subcommand("next", "The candidate to evaluate next (the same until a tell)");
  next->add_option("session", *nd, "Session folder")->required();
  next->add_flag("--policy", *np,
                 "Model sessions: train (or load) its MOPO policy and print the file to deploy");
  auto nb = std::make_shared<int>(1);
  next->add_option("--batch", *nb,
                   "Hand out this many distinct candidates to evaluate in parallel (pending ones first)")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  next->add_flag("--json", *nj, "Machine-readable output");
  next->callback([nd, np, nj, nb] { run_next(*nd, *np, *nj, *nb); });

  auto to = std::make_shared<TellOptions>();
  auto* tell = sel->add_subcommand("tell", "Record an evaluation (fsynced before it says so)");
  tell->add_option("session", to->dir, "Session folder")->required();
  tell->add_option("--candidate", to->candidate, "Candidate index")->required();
  tell->add_option("--returns", to->returns, "Episode returns, comma-separated");
  tell->add_option("--mean", to->mean, "Mean return (with --sem)");
  tell->add_option("--sem", to->sem, "Standard error of the mean (with --mean)");
  tell->add_option("--episodes", to->episodes, "Episodes behind --mean")->check(CLI::Range(1, 1 << 30));
  tell->add_option("--transitions", to->transitions, "Environment steps this evaluation used (budget)")
      ->check(CLI::Range(std::int64_t(0), std::int64_t(1) << 50));
  tell->add_option("--id", to->id,
                   "Evaluation id (default: from candidate and values); a repeated id is refused");
  tell->add_option("--row", to->row, "Distance row file 'i: d0 d1 ...' for this candidate's first tell");
  tell->add_flag("--json", to->json, "Machine-readable output");
  tell->callback([to] { run_tell(*to); });

  for (bool best : {false, true}) {
    auto d = std::make_shared<std::string>();
    auto j = std::make_shared<bool>(false);
    auto top = std::make_shared<int>(10);
    auto* c = sel->add_subcommand(
        best ? "best" : "status",
        best ? "The recommended candidate so far" : "Posterior table, recommendation and budget spent");
    c->add_option("session", *d, "Session folder")->required();
    c->add_flag("--json", *j, "Machine-readable output (every candidate)");
    if (!best)
      c->add_option("--top", *top, "Unevaluated candidates to list, by posterior mean")
          ->capture_default_str();
    c->callback([d, j, top, best] { run_status(*d, best, *j, *top); });
  }

  auto rd = std::make_shared<std::string>();
  auto rj = std::make_shared<bool>(false);
  auto* rep = sel->add_subcommand(
      "repair", "Move a session's damaged journal records aside (each reported) and keep the rest");
  rep->add_option("session", *rd, "Session folder")->required();
  rep->add_flag("--json", *rj, "Machine-readable output");
  rep->callback([rd, rj] { run_repair(*rd, *rj); });
}

}  // namespace boms::cli
