#include "loop/boms_run.hpp"

#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>

#include "core/progress.hpp"
#include "loop/baselines.hpp"
#include "loop/oracle.hpp"
#include "loop/report.hpp"
#include "loop/run_session.hpp"
#include "loop/run_setup.hpp"

namespace boms::loop {

namespace {
// A shell word for display: as it is when it is plain, else single-quoted.
std::string shell_word(const std::string& s) {
  bool plain = !s.empty();
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || std::strchr("-_./=:,+@%", c))) plain = false;
  if (plain) return s;
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// Each pick's regret against the best of the oracle's candidate means: BOMS's
// and the baselines' picks at their own oracle means (not the runs' noisy
// evaluations), Random's exact expectation with the same T.
void add_oracle_regrets(RunReport& rep, const RunContext& c, const nlohmann::json& o) {
  const auto mean_of = [&](int i) {
    return o.at("returns").at(c.set.candidates[i].hash).at("mean").get<double>();
  };
  rep.has_oracle = true;
  rep.oracle_best = o.at("spread").at("best").get<double>();
  rep.oracle_median = o.at("spread").at("median").get<double>();
  rep.oracle_worst = o.at("spread").at("worst").get<double>();
  if (rep.chosen >= 0) rep.regret_boms = rep.oracle_best - mean_of(rep.chosen);
  rep.random_T = o.at("random").at("T").get<int>();
  rep.regret_random = rep.oracle_best - o.at("random").at("mean_return").get<double>();
  if (rep.validation_pick >= 0) rep.regret_validation = rep.oracle_best - mean_of(rep.validation_pick);
  if (rep.ope_pick >= 0) rep.regret_ope = rep.oracle_best - mean_of(rep.ope_pick);
}
}  // namespace

std::string paper_normalized_text(double regret, double best) {
  if (!(best > 0)) return "n/a";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", 100.0 * regret / best);
  return buf;
}

std::string reproduce_command(const RunOptions& o, const std::string& task, const std::string& profile, int T,
                              int K) {
  std::string c = "boms --seed " + std::to_string(o.seed) + " run --task " + shell_word(task) + " --kind " +
                  shell_word(o.kind) + " --profile " + shell_word(profile) + " --T " + std::to_string(T) +
                  " --episodes " + std::to_string(K);
  if (!o.dataset_file.empty()) c += " --dataset " + shell_word(o.dataset_file);
  if (!o.manifest.empty()) c += " --candidates " + shell_word(o.manifest);
  if (o.distance_policy != "current") c += " --distance-policy " + shell_word(o.distance_policy);
  if (!o.baselines) c += " --no-baselines";
  if (o.oracle) c += " --oracle";
  if (o.no_oracle) c += " --no-oracle";
  return c;
}

RunReport run_boms(const RunOptions& o) {
  check_run_select(load_profile(o.profile));
  auto c = prepare_run(o);
  const std::optional<Eigen::MatrixXd> full = fixed_policy_distances(*c);
  const int done = open_run_session(*c, full);
  core::Progress progress("boms run " + c->name, c->T, "iterations");
  progress.set(done);
  for (int t = done + 1; t <= c->T; ++t) {
    run_iteration(*c);
    progress.set(t);
  }
  progress.finish();
  write_iterations_view(*c);

  const SessionResult r = session_result(*c);
  RunReport& rep = c->report;
  rep.iterations = r.tells;
  rep.chosen = r.recommendation.candidate;
  rep.chosen_return = r.recommendation.observed_mean;
  rep.chosen_normalized = envs::normalized_score(*c->spec, rep.chosen_return);
  rep.chosen_success = r.recommended_success_rate;
  rep.validation_success = rep.ope_success = std::numeric_limits<double>::quiet_NaN();
  rep.budget_transitions = r.transitions;
  rep.budget_percent = 100.0 * rep.budget_transitions / c->raw.size();

  std::optional<BaselinePicks> baselines;
  if (o.baselines) {
    baselines = run_baselines(*c);
    rep.validation_pick = baselines->validation;
    rep.validation_return = baselines->validation_return;
    rep.ope_pick = baselines->ope;
    rep.ope_return = baselines->ope_return;
    rep.validation_success = baselines->validation_success;
    rep.ope_success = baselines->ope_success;
  }
  std::optional<nlohmann::json> oracle;
  if ((o.oracle || c->profile.oracle) && !o.no_oracle) {
    const auto t0 = std::chrono::steady_clock::now();
    oracle = run_oracle(*c, baselines ? baselines->fqe : read_fqe(*c));
    rep.seconds_oracle = core::seconds_since(t0);
    add_oracle_regrets(rep, *c, *oracle);
  }
  write_report(*c, baselines ? &*baselines : nullptr, oracle ? &*oracle : nullptr);
  return rep;
}

}  // namespace boms::loop
