// Shared by the loop tests (test_profiles, test_boms_run, test_policy_cache,
// test_rambo_candidates): their scratch folder, a run's iteration records,
// and the options of a `tiny` run.
#pragma once

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "data/d4rl_hdf5.hpp"
#include "dynamics/candidates.hpp"
#include "loop/boms_run.hpp"
#include "loop/profile.hpp"

namespace boms::test {

inline std::string loop_root() {
  auto p = std::filesystem::path(BOMS_BINARY_DIR) / "test_tmp" / "loop";
  std::filesystem::create_directories(p);
  return p.string();
}

inline std::vector<nlohmann::json> records(const std::string& dir) {
  std::vector<nlohmann::json> out;
  std::ifstream f(dir + "/iterations.jsonl");
  std::string line;
  while (std::getline(f, line))
    if (!line.empty()) out.push_back(nlohmann::json::parse(line));
  return out;
}

inline loop::RunOptions tiny(const std::string& name) {
  loop::RunOptions o;
  o.profile = "tiny";
  o.name = name;
  o.runs_dir = loop_root() + "/runs";
  o.data_dir = loop_root() + "/data";
  std::filesystem::remove_all(o.runs_dir + "/" + name);
  return o;
}

// A tiny run (one iteration, no baselines) for its candidate set; the
// dataset's qlearning view and the tiny MOPO settings, as a PolicyCache needs.
struct TinyCandidates {
  std::string dir;
  dynamics::CandidateSet set;
  data::Dataset d;
  rl::MopoConfig cfg;
};
inline TinyCandidates tiny_candidates(const std::string& name) {
  auto o = tiny(name);
  o.iterations = 1;
  o.baselines = false;
  TinyCandidates t;
  t.dir = loop::run_boms(o).dir;
  t.set = dynamics::CandidateSet::load(t.dir + "/candidates/manifest.json");
  t.d = data::qlearning_view(data::read_d4rl(t.set.dataset));
  t.cfg = loop::mopo_for(loop::load_profile("tiny"), envs::task_spec(t.set.task), "medium");
  return t;
}

}  // namespace boms::test
