#include "loop/report.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/files.hpp"
#include "core/log.hpp"
#include "core/process.hpp"
#include "session/session.hpp"

namespace boms::loop {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// The run's session's count of negative posterior variances (select status's
// `negative_variances`), or null when the session cannot be read.
json negative_variances(const RunContext& c) {
  try {
    auto s = session::Session::open(c.session_dir(), session::Journal::Mode::read);
    const json j = s.summary();
    if (j.contains("negative_variances")) return j["negative_variances"];
  } catch (const std::exception& e) {
    spdlog::warn("report: the session's negative-variance count is not available: {}", e.what());
  }
  return nullptr;
}

json summary_of(const RunContext& c, const BaselinePicks* b, const json* oracle) {
  const RunReport& r = c.report;
  auto norm = [&](double x) { return envs::normalized_score(*c.spec, x); };
  json s = {{"task", c.spec->name},
            {"kind", c.options.kind},  // with --dataset: the kind of MOPO's (h, lambda)
            {"dataset_label", c.options.dataset_file.empty()
                                  ? c.spec->name + "-" + c.options.kind
                                  : fs::path(c.options.dataset_file).filename().string()},
            {"offline_defaults_from",
             c.spec->defaults(c.options.kind) ? c.spec->defaults(c.options.kind)->source : ""},
            {"profile", c.profile.name},
            {"candidates", c.n()},
            {"T", c.T},
            {"episodes", c.K},
            {"chosen", r.chosen},
            {"chosen_return", r.chosen_return},
            {"chosen_normalized", r.chosen_normalized},
            {"budget_transitions", r.budget_transitions},
            {"budget_percent", r.budget_percent},
            {"dataset", core::readable_path(c.dataset_path)},
            {"session", core::readable_path(c.session_dir())},
            {"seconds",
             {{"dataset", r.seconds_dataset},
              {"dynamics", r.seconds_dynamics},
              {"policies", r.seconds_policies},
              {"evaluation", r.seconds_evaluation},
              {"distance", r.seconds_distance},
              {"baselines", r.seconds_baselines}}}};
  s["score_name"] = c.spec->score_name;
  s["negative_variances"] = negative_variances(c);
  const bool success = c.spec->hooks != nullptr;  // tasks with a success rule (pen, door)
  if (success) s["chosen_success_rate"] = r.chosen_success;
  if (b) {
    s["baselines"] = {
        {"validation",
         {{"candidate", b->validation},
          {"return", b->validation_return},
          {"normalized", norm(b->validation_return)}}},
        {"ope", {{"candidate", b->ope}, {"return", b->ope_return}, {"normalized", norm(b->ope_return)}}}};
    if (success) {
      s["baselines"]["validation"]["success_rate"] = b->validation_success;
      s["baselines"]["ope"]["success_rate"] = b->ope_success;
    }
  }
  if (oracle)
    s["oracle"] = {{"spread", (*oracle)["spread"]},
                   {"random", (*oracle)["random"]},
                   {"min_kernel_eigenvalue_paper", (*oracle)["min_kernel_eigenvalue_paper"]},
                   {"min_kernel_eigenvalue_rms", (*oracle)["min_kernel_eigenvalue_rms"]}};
  return s;
}

void oracle_lines(std::ostream& md, const RunContext& c, const BaselinePicks* b, const json& o) {
  const auto& sp = o["spread"];
  const double best = sp["best"].get<double>();
  char buf[512];
  std::snprintf(
      buf, sizeof buf,
      "\nOracle (every candidate's policy, %d episodes each; oracle.csv): best %.1f, median %.1f, worst "
      "%.1f; the dataset's mean episode return %.1f. Regret of the picks above: BOMS %.1f",
      c.K, best, sp["median"].get<double>(), sp["worst"].get<double>(),
      sp["dataset_mean_episode_return"].get<double>(), best - c.report.chosen_return);
  md << buf;
  if (b) {
    std::snprintf(buf, sizeof buf, ", Validation %.1f, OPE %.1f", best - b->validation_return,
                  best - b->ope_return);
    md << buf;
  }
  std::snprintf(buf, sizeof buf,
                "; Random with the same T = %d (its exact expectation, on the oracle's evaluations) %.1f",
                o["random"]["T"].get<int>(), best - o["random"]["mean_return"].get<double>());
  md << buf
     << " (returns are noisy K-episode means).\n\nMinimum eigenvalue of the RBF kernel matrix of the full "
        "distance matrix (symmetrized), at the median distance as lengthscale: paper distance "
     << o["min_kernel_eigenvalue_paper"]["1.0x_median"].get<double>() << ", RMS distance "
     << o["min_kernel_eigenvalue_rms"]["1.0x_median"].get<double>() << " (negative: not PSD).\n";
}

void write_markdown(const RunContext& c, const BaselinePicks* b, const json* oracle) {
  std::ostringstream md;
  auto norm = [&](double x) { return envs::normalized_score(*c.spec, x); };
  md << "# BOMS run " << c.name << "\n\n";
  // A user's file is labelled by the file, not as data this run made by protocol.
  const std::string data_label =
      c.options.dataset_file.empty()
          ? c.spec->name + "-" + c.options.kind
          : c.spec->name + " on " + fs::path(c.options.dataset_file).filename().string();
  md << "Task " << data_label << ", profile " << c.profile.name << ", seed " << c.options.seed << ", "
     << c.n() << " candidates, T = " << c.T << ", K = " << c.K << " episodes per evaluation.\n\n";
  md << "Reproduce: `" << reproduce_command(c.options, c.spec->name, c.profile.name, c.T, c.K) << "`\n\n";
  const bool success = c.spec->hooks != nullptr;  // tasks with a success rule: the door table's column
  md << "| selection | candidate | seed/epoch | online return | " << c.spec->score_name << " |"
     << (success ? " success rate |\n|---|---|---|---|---|---|\n" : "\n|---|---|---|---|---|\n");
  auto row = [&](const char* who, int i, double r, double rate) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "| %s | %d | %d/%d | %.1f | %.1f |", who, i, c.set.candidates[i].seed,
                  c.set.candidates[i].epoch, r, norm(r));
    md << buf;
    if (success) {
      std::snprintf(buf, sizeof buf, " %.2f |", rate);
      md << buf;
    }
    md << "\n";
  };
  row("BOMS (best observed)", c.report.chosen, c.report.chosen_return, c.report.chosen_success);
  if (b) {
    row("Validation (lowest holdout MSE)", b->validation, b->validation_return, b->validation_success);
    row("OPE (highest FQE)", b->ope, b->ope_return, b->ope_success);
  }
  if (oracle) oracle_lines(md, c, b, *oracle);
  md << "\nOnline budget: " << c.report.budget_transitions << " transitions (" << c.report.budget_percent
     << "% of the offline dataset). Baseline picks are evaluated for this report and not charged.\n\n";
  const json neg = negative_variances(c);
  if (neg.is_object() && neg.value("total", 0LL) > 0)
    md << "The GP's posterior variance came out negative for " << neg["total"].get<long long>()
       << " unevaluated candidate(s) over the run's posteriors (distance rows under different policies are "
          "inconsistent); handled by `"
       << neg["handled_by"].get<std::string>() << "` ([select] negative_variance).\n\n";
  md << "Session (the run's journal; `boms select status " << c.session_dir()
     << "`): session/. Iterations: "
        "iterations.jsonl. Plot: returns.png.\n";
  core::write_file_atomic(c.dir + "/report.md", md.str());
}

void write_plot(const std::string& dir) {
  // matplotlib from Debian (python3-matplotlib); the run is complete without it.
  std::string script = dir + "/plot.py";
  core::write_file_atomic(script, R"PY(import json, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
recs = [json.loads(l) for l in open(sys.argv[1] + "/iterations.jsonl") if l.strip()]
t = [r["t"] for r in recs]
obs = [r["mean_return"] for r in recs]
best = [max(obs[: i + 1]) for i in range(len(obs))]
fig, ax = plt.subplots(figsize=(6, 4))
ax.plot(t, obs, "o", label="observed return (mean of K episodes)")
ax.step(t, best, where="post", label="running best")
ax.set_xlabel("iteration t")
ax.set_ylabel("return")
ax.set_title(sys.argv[2])
ax.legend()
fig.tight_layout()
fig.savefig(sys.argv[1] + "/returns.png", dpi=120)
)PY");
  const std::string title = "BOMS: " + fs::path(dir).filename().string();
  // No shell: the run folder and title are argv entries, whatever characters they hold.
  if (core::run_process({"/usr/bin/python3", script, dir, title}) != 0)
    spdlog::warn("plot not written (needs /usr/bin/python3 with python3-matplotlib)");
}

}  // namespace

void write_report(const RunContext& c, const BaselinePicks* b, const json* oracle) {
  core::write_file_atomic(c.dir + "/summary.json", summary_of(c, b, oracle).dump(2) + "\n");
  write_markdown(c, b, oracle);
  write_plot(c.dir);
}

}  // namespace boms::loop
