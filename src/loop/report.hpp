// The end of a run: summary.json, report.md (with the line that reproduces
// it) and returns.png (matplotlib, when /usr/bin/python3 has it).
#pragma once

#include <nlohmann/json.hpp>

#include "loop/baselines.hpp"
#include "loop/run_session.hpp"
#include "loop/run_setup.hpp"

namespace boms::loop {

// baselines / oracle: null when the run had none.
void write_report(const RunContext& c, const BaselinePicks* baselines, const nlohmann::json* oracle);

}  // namespace boms::loop
