// `boms run --oracle`: every candidate's policy evaluated online (the true
// spread of the set), the full paper and RMS distance matrices (each row
// under the candidate's own policy) with the smallest eigenvalue of their RBF
// kernel (the PSD check), and what Random would pick with T of these
// evaluations (select::RandomSelector). oracle.json (resumable, one write per
// value) and oracle.csv in the run folder.
#pragma once

#include <nlohmann/json.hpp>

#include "loop/run_setup.hpp"

namespace boms::loop {

// fqe: the baselines' FQE values (for oracle.csv; may be empty).
nlohmann::json run_oracle(RunContext& c, const nlohmann::json& fqe);

}  // namespace boms::loop
