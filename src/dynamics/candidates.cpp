#include "dynamics/candidates.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "nn/serialize.hpp"

namespace boms::dynamics {

namespace fs = std::filesystem;

std::string file_hash(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path, "a readable candidate file", "cannot open");
  std::uint64_t h = 1469598103934665603ULL;
  char buf[1 << 16];
  while (in) {
    in.read(buf, sizeof buf);
    for (std::streamsize i = 0; i < in.gcount(); ++i) {
      h ^= static_cast<unsigned char>(buf[i]);
      h *= 1099511628211ULL;
    }
  }
  char out[17];
  std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(h));
  return out;
}

void save_candidate(ProbabilisticEnsemble& m, const std::string& path, int seed, int epoch, double mse) {
  std::string e;
  for (int x : m->elites()) e += (e.empty() ? "" : ",") + std::to_string(x);
  nn::save_module(*m, path,
                  {{"seed", std::to_string(seed)}, {"epoch", std::to_string(epoch)},
                   {"holdout_mse", std::to_string(mse)}, {"elites", e},
                   {"obs_dim", std::to_string(m->obs_dim)}, {"act_dim", std::to_string(m->act_dim)}});
}

std::string CandidateSet::path(int i) const { return (fs::path(dir) / candidates.at(i).file).string(); }

void CandidateSet::save(const std::string& p) {
  nlohmann::json j;
  j["format"] = "boms-candidates-1";
  j["task"] = task;
  j["dataset"] = dataset;
  j["obs_dim"] = obs_dim;
  j["act_dim"] = act_dim;
  j["model"] = {{"members", model.members}, {"elites", model.elites}, {"hidden", model.hidden}};
  for (const auto& c : candidates)
    j["candidates"].push_back(
        {{"seed", c.seed}, {"epoch", c.epoch}, {"holdout_mse", c.holdout_mse}, {"file", c.file}, {"hash", c.hash}});
  std::string tmp = p + ".tmp";
  {
    std::ofstream f(tmp);
    if (!f) throw IoError(p, "a writable manifest path", "cannot open");
    f << j.dump(2) << "\n";
  }
  fs::rename(tmp, p);
  dir = fs::path(p).parent_path().string();
}

CandidateSet CandidateSet::load(const std::string& p) {
  std::ifstream f(p);
  if (!f) throw IoError(p, "a candidate manifest (JSON)", "no such file or unreadable");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(f);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(p, "valid JSON", std::string("a parse error: ") + e.what());
  }
  CandidateSet s;
  s.dir = fs::path(p).parent_path().string();
  auto field = [&](const nlohmann::json& o, const std::string& key, const std::string& where) -> const nlohmann::json& {
    if (!o.is_object() || !o.contains(key)) throw InputError(p + ": " + where, "a field '" + key + "'", "none");
    return o.at(key);
  };
  try {
    s.task = field(j, "task", "manifest").get<std::string>();
    s.dataset = j.value("dataset", "");
    s.obs_dim = field(j, "obs_dim", "manifest").get<int>();
    s.act_dim = field(j, "act_dim", "manifest").get<int>();
    const auto& m = field(j, "model", "manifest");
    s.model.members = field(m, "members", "model").get<int>();
    s.model.elites = field(m, "elites", "model").get<int>();
    s.model.hidden = field(m, "hidden", "model").get<std::vector<int>>();
    s.model.weight_decay.assign(s.model.hidden.size() + 1, 0.0);
    const auto& list = field(j, "candidates", "manifest");
    if (!list.is_array() || list.empty()) throw InputError(p + ": candidates", "a non-empty array", "none");
    for (std::size_t i = 0; i < list.size(); ++i) {
      std::string w = "candidates[" + std::to_string(i) + "]";
      Candidate c;
      c.seed = field(list[i], "seed", w).get<int>();
      c.epoch = field(list[i], "epoch", w).get<int>();
      c.holdout_mse = field(list[i], "holdout_mse", w).get<double>();
      c.file = field(list[i], "file", w).get<std::string>();
      c.hash = field(list[i], "hash", w).get<std::string>();
      if (!std::isfinite(c.holdout_mse) || c.holdout_mse < 0)
        throw InputError(p + ": " + w + ".holdout_mse", "a finite number >= 0", std::to_string(c.holdout_mse));
      s.candidates.push_back(c);
    }
  } catch (const nlohmann::json::type_error& e) {
    throw InputError(p, "fields of the right types (see docs)", e.what());
  }
  if (s.obs_dim <= 0 || s.act_dim <= 0 || s.model.members <= 0 || s.model.elites <= 0 || s.model.elites > s.model.members)
    throw InputError(p, "positive dims and 0 < elites <= members", "obs_dim " + std::to_string(s.obs_dim) + ", act_dim " +
                                                                        std::to_string(s.act_dim));
  return s;
}

ProbabilisticEnsemble CandidateSet::load_model(int i) const {
  if (i < 0 || i >= size())
    throw InputError("candidate index", "in [0, " + std::to_string(size()) + ")", std::to_string(i));
  std::string f = path(i);
  std::string h = file_hash(f);
  if (h != candidates[i].hash)
    throw InputError(f, "content hash " + candidates[i].hash + " (from the manifest)", "hash " + h + " (file changed?)");
  ProbabilisticEnsemble m(obs_dim, act_dim, model);
  auto meta = nn::load_module(*m, f);
  if (meta.count("obs_dim") && std::stoi(meta["obs_dim"]) != obs_dim)
    throw InputError(f, "a model with obs_dim " + std::to_string(obs_dim), "obs_dim " + meta["obs_dim"]);
  m->eval();
  return m;
}

}  // namespace boms::dynamics
