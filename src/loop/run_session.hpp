// The BOMS loop of a run as a selection session (session/session.hpp) in
// runs/NAME/session, the same journal `boms select` keeps: each iteration
// asks (journaled), trains or loads the candidate's MOPO policy, evaluates it
// online for K episodes, computes its distance row when the session lacks
// it, and tells (journaled, with a note: t, the posterior, timings). The
// journal is the run's only state: --resume replays it, and
// `boms select status runs/NAME/session` reads it while the run goes on (the
// session is locked only around each ask and each tell). iterations.jsonl is
// a view of the journal, rewritten after each tell.
#pragma once

#include <Eigen/Core>
#include <optional>

#include "loop/run_setup.hpp"
#include "select/selector.hpp"

namespace boms::loop {

// Refuses a profile whose [select] table asks for a score covariate a run
// cannot supply (score_prior > 0 with score = "fqe"): ConfigError.
void check_run_select(const Profile& p);
// Creates the run's session (unless --resume finds it) and returns its tells so far.
int open_run_session(RunContext& c, const std::optional<Eigen::MatrixXd>& full);
// One iteration, t = tells + 1.
void run_iteration(RunContext& c);
// Rewrites iterations.jsonl from the journal.
void write_iterations_view(const RunContext& c);
// The session's recommendation and budget after the loop.
struct SessionResult {
  select::Recommendation recommendation;
  std::int64_t transitions = 0;
  int tells = 0;
  // Over every evaluation of the recommended candidate: the fraction of its
  // episodes that succeeded (tasks with a success rule; NaN otherwise).
  double recommended_success_rate = 0;
};
SessionResult session_result(const RunContext& c);

}  // namespace boms::loop
