#include "distance/variants.hpp"

#include <algorithm>

#include "core/error.hpp"

namespace boms::distance {

namespace {
DistanceConfig cfg(DistanceKind kind, double alpha, int l) {
  DistanceConfig c;
  c.kind = kind;
  c.alpha = alpha;
  c.rollout_length = l;
  return c;
}
}  // namespace

const std::vector<DistanceVariant>& distance_variants() {
  using S = DistanceVariant::Source;
  const auto paper = DistanceKind::paper;
  static const std::vector<DistanceVariant> v = {
      {"paper", "the paper's distance, one step, alpha 1", S::own_policy, cfg(paper, 1.0, 1), ""},
      {"paper-alpha0.1", "the paper's distance with the reward term weighted 0.1", S::own_policy,
       cfg(paper, 0.1, 1), ""},
      {"paper-alpha10", "the paper's distance with the reward term weighted 10", S::own_policy,
       cfg(paper, 10.0, 1), ""},
      {"paper-l5", "the paper's distance over 5-step model rollouts", S::own_policy, cfg(paper, 1.0, 5), ""},
      {"paper-l20", "the paper's distance over 20-step model rollouts", S::own_policy, cfg(paper, 1.0, 20),
       ""},
      {"rms", "root mean square of [s', r] differences (Euclidean: its RBF kernel is PSD)", S::own_policy,
       cfg(DistanceKind::rms, 1.0, 1), ""},
      {"weights", "L2 distance of the models' weights and biases (no policy)", S::weights, cfg(paper, 1.0, 1),
       "weights"},
      {"fixed-model-based", "every row under the policy of the lowest-validation-loss candidate",
       S::fixed_policy, cfg(paper, 1.0, 1), "model-based"},
      {"fixed-model-free", "every row under SAC trained on the dataset alone", S::fixed_policy,
       cfg(paper, 1.0, 1), "model-free"},
      {"fixed-uniform", "every row under uniform random actions", S::fixed_policy, cfg(paper, 1.0, 1),
       "uniform"},
  };
  return v;
}

std::vector<std::string> distance_variant_names() {
  std::vector<std::string> n;
  for (const auto& v : distance_variants()) n.push_back(v.name);
  return n;
}

std::vector<std::string> distance_variant_names(DistanceVariant::Source source) {
  std::vector<std::string> n;
  for (const auto& v : distance_variants())
    if (v.source == source) n.push_back(v.name);
  return n;
}

const DistanceVariant& distance_variant(const std::string& name, const std::string& where) {
  const auto& all = distance_variants();
  auto it = std::find_if(all.begin(), all.end(), [&](const DistanceVariant& v) { return v.name == name; });
  if (it != all.end()) return *it;
  std::string known;
  for (const auto& v : all) known += (known.empty() ? "" : ", ") + v.name;
  throw InputError(where, "a distance variant among " + known, "'" + name + "'");
}

std::vector<std::string> distance_policies() {
  std::vector<std::string> p = {"current"};
  for (const auto& v : distance_variants())
    if (v.source != DistanceVariant::Source::own_policy) p.push_back(v.policy);
  return p;
}

std::string distance_variant_help() {
  std::string s;
  for (const auto& v : distance_variants()) s += (s.empty() ? "" : "; ") + v.name + ": " + v.description;
  return s;
}

}  // namespace boms::distance
