#include "dynamics/manifest.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/files.hpp"
#include "core/hash.hpp"

namespace boms::dynamics {

namespace fs = std::filesystem;

std::string file_hash(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path, "a readable candidate file", "cannot open");
  core::Fnv1a h;
  char buf[1 << 16];
  while (in) {
    in.read(buf, sizeof buf);
    h.add(buf, static_cast<std::size_t>(in.gcount()));
  }
  return core::hex16(h.value());
}

int CandidateSet::lowest_holdout_mse() const {
  require(!candidates.empty(), dir.empty() ? "candidate set" : dir, "at least one candidate", "none");
  int best = 0;
  for (int i = 1; i < size(); ++i)
    if (candidates[i].holdout_mse < candidates[best].holdout_mse) best = i;
  return best;
}

std::vector<double> CandidateSet::validation_scores() const {
  std::vector<double> z(candidates.size());
  for (std::size_t i = 0; i < z.size(); ++i) z[i] = -candidates[i].holdout_mse;
  return z;
}

std::string CandidateSet::path(int i) const { return (fs::path(dir) / candidates.at(i).file).string(); }
std::string CandidateSet::policy_path(int i) const {
  const auto& p = candidates.at(i).policy;
  return p.empty() ? std::string() : (fs::path(dir) / p).string();
}

void CandidateSet::save(const std::string& p) {
  nlohmann::json j;
  j["format"] = "boms-candidates-1";
  j["task"] = task;
  j["dataset"] = dataset;
  j["obs_dim"] = obs_dim;
  j["act_dim"] = act_dim;
  j["model"] = {{"members", model.members}, {"elites", model.elites}, {"hidden", model.hidden}};
  for (const auto& c : candidates)
    j["candidates"].push_back(c.policy.empty() ? nlohmann::json{{"seed", c.seed},
                                                                {"epoch", c.epoch},
                                                                {"holdout_mse", c.holdout_mse},
                                                                {"file", c.file},
                                                                {"hash", c.hash}}
                                               : nlohmann::json{{"seed", c.seed},
                                                                {"epoch", c.epoch},
                                                                {"holdout_mse", c.holdout_mse},
                                                                {"file", c.file},
                                                                {"hash", c.hash},
                                                                {"policy", c.policy}});
  core::write_file_atomic(p, j.dump(2) + "\n");
  dir = fs::path(p).parent_path().string();
}

CandidateSet CandidateSet::load(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  if (!f) throw IoError(p, "a candidate manifest (JSON)", "no such file or unreadable");
  std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  CandidateSet s = parse(text, p);
  s.dir = fs::path(p).parent_path().string();
  return s;
}

namespace {

using nlohmann::json;

// Typed, range-checked field access; errors name the manifest, the object and the key.
struct Fields {
  const std::string& p;
  static std::string kind(const json& v) { return std::string(v.type_name()); }
  const json& field(const json& o, const std::string& key, const std::string& where) const {
    if (!o.is_object()) throw InputError(p + ": " + where, "a JSON object", kind(o));
    if (!o.contains(key)) throw InputError(p + ": " + where, "a field '" + key + "'", "none");
    return o.at(key);
  }
  int integer(const json& o, const std::string& key, const std::string& where, long lo, long hi) const {
    const json& v = field(o, key, where);
    if (!v.is_number_integer())
      throw InputError(p + ": " + where + "." + key, "an integer", kind(v) + " " + v.dump());
    long x = v.is_number_unsigned()
                 ? (v.get<std::uint64_t>() > static_cast<std::uint64_t>(hi) ? hi + 1 : v.get<long>())
                 : v.get<long>();
    if (x < lo || x > hi)
      throw InputError(p + ": " + where + "." + key,
                       "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", v.dump());
    return static_cast<int>(x);
  }
  std::string string(const json& o, const std::string& key, const std::string& where) const {
    const json& v = field(o, key, where);
    if (!v.is_string()) throw InputError(p + ": " + where + "." + key, "a string", kind(v));
    return v.get<std::string>();
  }
  // A path relative to the manifest's folder.
  std::string relative_path(const json& o, const std::string& key, const std::string& where) const {
    std::string f = string(o, key, where);
    if (f.empty() || fs::path(f).is_absolute())
      throw InputError(p + ": " + where + "." + key, "a non-empty path relative to the manifest's folder",
                       "'" + f + "'");
    return f;
  }
};

EnsembleConfig parse_model(const Fields& F, const json& m) {
  EnsembleConfig c;
  c.members = F.integer(m, "members", "model", 1, 1000);
  c.elites = F.integer(m, "elites", "model", 1, 1000);
  if (c.elites > c.members)
    throw InputError(F.p + ": model.elites", "at most members (" + std::to_string(c.members) + ")",
                     std::to_string(c.elites));
  const json& hidden = F.field(m, "hidden", "model");
  if (!hidden.is_array() || hidden.empty() || hidden.size() > 64)
    throw InputError(F.p + ": model.hidden", "an array of 1 to 64 layer widths",
                     Fields::kind(hidden) + " " + hidden.dump());
  c.hidden.clear();
  for (std::size_t l = 0; l < hidden.size(); ++l) {
    if (!hidden[l].is_number_integer() || hidden[l].get<long>() < 1 || hidden[l].get<long>() > 100000)
      throw InputError(F.p + ": model.hidden[" + std::to_string(l) + "]", "an integer width in [1, 100000]",
                       hidden[l].dump());
    c.hidden.push_back(hidden[l].get<int>());
  }
  c.weight_decay.assign(c.hidden.size() + 1, 0.0);
  return c;
}

Candidate parse_candidate(const Fields& F, const json& e, const std::string& w) {
  Candidate c;
  c.seed = F.integer(e, "seed", w, 0, 1 << 30);
  c.epoch = F.integer(e, "epoch", w, 0, 1 << 30);
  const json& mse = F.field(e, "holdout_mse", w);
  if (!mse.is_number() || !std::isfinite(mse.get<double>()) || mse.get<double>() < 0)
    throw InputError(F.p + ": " + w + ".holdout_mse", "a finite number >= 0", mse.dump());
  c.holdout_mse = mse.get<double>();
  c.file = F.relative_path(e, "file", w);
  c.hash = F.string(e, "hash", w);
  if (c.hash.size() != 16 || c.hash.find_first_not_of("0123456789abcdef") != std::string::npos)
    throw InputError(F.p + ": " + w + ".hash", "16 lowercase hex digits (FNV-1a 64)", "'" + c.hash + "'");
  if (e.contains("policy")) c.policy = F.relative_path(e, "policy", w);
  return c;
}

}  // namespace

CandidateSet CandidateSet::parse(const std::string& text, const std::string& p) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for numbers like 1e999
    throw InputError(p, "valid JSON", std::string("a parse error: ") + e.what());
  }
  const Fields F{p};
  CandidateSet s;
  if (!j.is_object()) throw InputError(p, "a JSON object (a boms candidate manifest)", Fields::kind(j));
  if (j.contains("format")) {
    const json& f = j.at("format");
    if (!f.is_string() || f.get<std::string>() != "boms-candidates-1")
      throw InputError(p + ": format", "\"boms-candidates-1\"", f.dump());
  }
  s.task = F.string(j, "task", "manifest");
  if (j.contains("dataset")) s.dataset = F.string(j, "dataset", "manifest");
  s.obs_dim = F.integer(j, "obs_dim", "manifest", 1, 100000);
  s.act_dim = F.integer(j, "act_dim", "manifest", 1, 100000);
  s.model = parse_model(F, F.field(j, "model", "manifest"));
  const json& list = F.field(j, "candidates", "manifest");
  if (!list.is_array() || list.empty())
    throw InputError(p + ": candidates", "a non-empty array",
                     Fields::kind(list) + (list.is_array() ? " (empty)" : ""));
  for (std::size_t i = 0; i < list.size(); ++i)
    s.candidates.push_back(parse_candidate(F, list[i], "candidates[" + std::to_string(i) + "]"));
  return s;
}

}  // namespace boms::dynamics
