#include "bank/bank.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>

#include "core/error.hpp"
#include "core/files.hpp"
#include "core/hash.hpp"

namespace boms::bank {

namespace {

using nlohmann::json;
constexpr const char* kFormat = "boms-bank/1";

const json& field(const json& j, const char* key, const std::string& where) {
  if (!j.is_object() || !j.contains(key))
    throw InputError(where + "." + key, "a field '" + std::string(key) + "'", "none");
  return j.at(key);
}

std::string text_field(const json& j, const char* key, const std::string& where) {
  const json& v = field(j, key, where);
  if (!v.is_string()) throw InputError(where + "." + key, "a string", v.dump());
  return v.get<std::string>();
}

double finite_number(const json& v, const std::string& where) {
  if (!v.is_number()) throw InputError(where, "a finite number", v.dump());
  const double x = v.get<double>();
  if (!std::isfinite(x)) throw InputError(where, "a finite number", v.dump());
  return x;
}

BankCandidate read_candidate(const json& c, const std::string& where) {
  BankCandidate b;
  b.policy = text_field(c, "policy", where);
  const json& r = field(c, "returns", where);
  if (!r.is_array() || r.empty())
    throw InputError(where + ".returns", "a non-empty array of episode returns", r.dump());
  for (std::size_t k = 0; k < r.size(); ++k)
    b.returns.push_back(finite_number(r[k], where + ".returns[" + std::to_string(k) + "]"));
  b.holdout_mse = finite_number(field(c, "holdout_mse", where), where + ".holdout_mse");
  if (b.holdout_mse < 0) throw InputError(where + ".holdout_mse", ">= 0", std::to_string(b.holdout_mse));
  b.fqe = finite_number(field(c, "fqe", where), where + ".fqe");
  if (c.contains("successes")) {
    const json& s = c.at("successes");
    if (!s.is_array() || s.size() != r.size())
      throw InputError(where + ".successes",
                       "an array of " + std::to_string(r.size()) + " 0/1 values (one per return)",
                       s.is_array() ? std::to_string(s.size()) + " values" : s.dump().substr(0, 40));
    for (std::size_t k = 0; k < s.size(); ++k) {
      if (!s[k].is_number_integer() || (s[k].get<int>() != 0 && s[k].get<int>() != 1))
        throw InputError(where + ".successes[" + std::to_string(k) + "]", "0 or 1", s[k].dump());
      b.successes.push_back(s[k].get<int>());
    }
  }
  return b;
}

Eigen::MatrixXd read_matrix(const json& m, int n, const std::string& where) {
  if (!m.is_array() || static_cast<int>(m.size()) != n)
    throw InputError(where, std::to_string(n) + " rows (one per candidate)",
                     m.is_array() ? std::to_string(m.size()) : m.dump().substr(0, 40));
  Eigen::MatrixXd d(n, n);
  for (int i = 0; i < n; ++i) {
    const std::string wi = where + "[" + std::to_string(i) + "]";
    if (!m[i].is_array() || static_cast<int>(m[i].size()) != n)
      throw InputError(wi, std::to_string(n) + " distances",
                       m[i].is_array() ? std::to_string(m[i].size()) : m[i].dump().substr(0, 40));
    for (int j = 0; j < n; ++j) {
      d(i, j) = finite_number(m[i][j], wi + "[" + std::to_string(j) + "]");
      if (d(i, j) < 0)
        throw InputError(wi + "[" + std::to_string(j) + "]", "a distance >= 0", std::to_string(d(i, j)));
    }
    if (d(i, i) != 0)
      throw InputError(wi + "[" + std::to_string(i) + "]", "0 (a model's distance to itself)",
                       std::to_string(d(i, i)));
  }
  return d;
}

}  // namespace

double BankCandidate::true_value() const {
  return std::accumulate(returns.begin(), returns.end(), 0.0) / static_cast<double>(returns.size());
}

double BankCandidate::success_rate() const {
  if (successes.empty()) return NAN;
  return std::accumulate(successes.begin(), successes.end(), 0.0) / static_cast<double>(successes.size());
}

bool Bank::has_successes() const {
  return !candidates.empty() && std::all_of(candidates.begin(), candidates.end(),
                                            [](const BankCandidate& c) { return !c.successes.empty(); });
}

int Bank::best() const {
  int b = 0;
  for (int i = 1; i < n(); ++i)
    if (candidates[i].true_value() > candidates[b].true_value()) b = i;
  return b;
}

const Eigen::MatrixXd& Bank::distance(const std::string& variant, const std::string& where) const {
  auto it = distances.find(variant);
  if (it == distances.end()) {
    std::string have;
    for (const auto& [k, v] : distances) have += (have.empty() ? "" : ", ") + k;
    throw InputError(where, "a distance variant of the bank " + dataset + " (" + have + ")",
                     "'" + variant + "'");
  }
  return it->second;
}

Bank parse_bank(const std::string& text, const std::string& where) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw InputError(where, "a JSON bank file (" + std::string(kFormat) + ")",
                     std::string("unparsable: ") + e.what());
  }
  if (!j.is_object()) throw InputError(where, "a JSON object", j.dump().substr(0, 40));
  const std::string format = text_field(j, "format", where);
  if (format != kFormat)
    throw InputError(where + ".format", std::string("'") + kFormat + "'", "'" + format + "'");
  Bank b;
  b.dataset = text_field(j, "dataset", where);
  b.task = text_field(j, "task", where);
  b.kind = text_field(j, "kind", where);
  const json& bw = field(j, "built_with", where);
  if (!bw.is_object())
    throw InputError(where + ".built_with", "an object of strings", bw.dump().substr(0, 40));
  for (const auto& [k, v] : bw.items()) {
    if (!v.is_string()) throw InputError(where + ".built_with." + k, "a string", v.dump());
    b.built_with[k] = v.get<std::string>();
  }
  const json& cs = field(j, "candidates", where);
  if (!cs.is_array() || cs.size() < 2)
    throw InputError(where + ".candidates", "an array of at least 2 candidates", cs.dump().substr(0, 40));
  for (std::size_t i = 0; i < cs.size(); ++i)
    b.candidates.push_back(read_candidate(cs[i], where + ".candidates[" + std::to_string(i) + "]"));
  if (j.contains("d4rl_scores")) {
    const json& s = j.at("d4rl_scores");
    b.d4rl_random = finite_number(field(s, "random", where + ".d4rl_scores"), where + ".d4rl_scores.random");
    b.d4rl_expert = finite_number(field(s, "expert", where + ".d4rl_scores"), where + ".d4rl_scores.expert");
    if (b.d4rl_expert == b.d4rl_random)
      throw InputError(where + ".d4rl_scores", "an expert reference different from the random one",
                       "both " + std::to_string(b.d4rl_random));
  }
  const json& ds = field(j, "distances", where);
  if (!ds.is_object() || ds.empty())
    throw InputError(where + ".distances", "an object of N x N matrices, one per kernel variant",
                     ds.dump().substr(0, 40));
  for (const auto& [k, m] : ds.items()) b.distances[k] = read_matrix(m, b.n(), where + ".distances." + k);
  if (j.contains("policy_matrices")) {
    const json& pm = j.at("policy_matrices");
    const std::string w = where + ".policy_matrices";
    if (!pm.is_object())
      throw InputError(w, "an object: variant -> one N x N matrix per candidate", pm.dump().substr(0, 40));
    for (const auto& [k, list] : pm.items()) {
      if (!b.distances.count(k))
        throw InputError(w + "." + k, "a variant that the bank's distances hold", "'" + k + "'");
      if (!list.is_array() || static_cast<int>(list.size()) != b.n())
        throw InputError(w + "." + k, std::to_string(b.n()) + " matrices (one per candidate's policy)",
                         list.is_array() ? std::to_string(list.size()) : list.dump().substr(0, 40));
      for (int i = 0; i < b.n(); ++i) {
        const std::string wi = w + "." + k + "[" + std::to_string(i) + "]";
        Eigen::MatrixXd m = read_matrix(list[i], b.n(), wi);
        const double gap = (m.row(i) - b.distances.at(k).row(i)).cwiseAbs().maxCoeff();
        if (gap > 1e-4 * (1.0 + b.distances.at(k).row(i).cwiseAbs().maxCoeff()))
          throw InputError(wi + "[" + std::to_string(i) + "]",
                           "the row distances." + k + "[" + std::to_string(i) +
                               "] (the matrix under candidate " + std::to_string(i) +
                               "'s policy holds its row)",
                           "a row that differs by " + std::to_string(gap));
        b.policy_matrices[k].push_back(std::move(m));
      }
    }
  }
  return b;
}

Bank read_bank(const std::string& path) {
  if (!std::filesystem::exists(path)) throw InputError("bank " + path, "a bank file", "no such file");
  return parse_bank(core::read_text(path, "bank file"), "bank " + path);
}

std::string bank_json(const Bank& b) {
  json j = {{"format", kFormat},
            {"dataset", b.dataset},
            {"task", b.task},
            {"kind", b.kind},
            {"built_with", b.built_with}};
  json cs = json::array();
  for (const auto& c : b.candidates) {
    json e = {{"policy", c.policy}, {"returns", c.returns}, {"holdout_mse", c.holdout_mse}, {"fqe", c.fqe}};
    if (!c.successes.empty()) e["successes"] = c.successes;
    cs.push_back(e);
  }
  j["candidates"] = cs;
  if (b.has_d4rl_scores()) j["d4rl_scores"] = {{"random", b.d4rl_random}, {"expert", b.d4rl_expert}};
  json ds = json::object();
  for (const auto& [k, d] : b.distances) {
    json rows = json::array();
    for (int i = 0; i < d.rows(); ++i) {
      std::vector<double> r(d.cols());
      for (int c = 0; c < d.cols(); ++c) r[c] = d(i, c);
      rows.push_back(r);
    }
    ds[k] = rows;
  }
  j["distances"] = ds;
  if (!b.policy_matrices.empty()) {
    json pm = json::object();
    for (const auto& [k, list] : b.policy_matrices) {
      json ms = json::array();
      for (const auto& m : list) {
        json rows = json::array();
        for (int i = 0; i < m.rows(); ++i) {
          std::vector<double> r(m.cols());
          for (int c = 0; c < m.cols(); ++c) r[c] = m(i, c);
          rows.push_back(r);
        }
        ms.push_back(rows);
      }
      pm[k] = ms;
    }
    j["policy_matrices"] = pm;
  }
  return j.dump(1) + "\n";
}

void write_bank(const std::string& path, const Bank& b) { core::write_file_atomic(path, bank_json(b)); }

namespace {
std::map<std::string, int> label_counts(const std::vector<Bank>& banks) {
  std::map<std::string, int> n;
  for (const Bank& b : banks) ++n[b.dataset];
  return n;
}
std::string built_with_or(const Bank& b, const std::string& key, const std::string& fallback) {
  auto it = b.built_with.find(key);
  return it == b.built_with.end() || it->second.empty() ? fallback : it->second;
}
}  // namespace

void disambiguate_labels(std::vector<Bank>& banks) {
  auto step = [&](auto suffix) {
    const auto n = label_counts(banks);
    std::vector<std::string> next;
    for (std::size_t k = 0; k < banks.size(); ++k)
      next.push_back(n.at(banks[k].dataset) > 1 ? banks[k].dataset + "-" + suffix(k) : banks[k].dataset);
    for (std::size_t k = 0; k < banks.size(); ++k) banks[k].dataset = next[k];
  };
  step([&](std::size_t k) {
    return std::filesystem::path(built_with_or(banks[k], "profile", "profile")).stem().string();
  });
  step([&](std::size_t k) { return "s" + built_with_or(banks[k], "seed", "?"); });
  step([&](std::size_t k) { return std::to_string(k); });
}

}  // namespace boms::bank
