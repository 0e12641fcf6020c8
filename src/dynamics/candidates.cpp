#include "dynamics/candidates.hpp"

#include "core/error.hpp"
#include "nn/serialize.hpp"

namespace boms::dynamics {

void save_candidate(ProbabilisticEnsemble& m, const std::string& path, int seed, int epoch, double mse) {
  std::string e;
  for (int x : m->elites()) {
    if (!e.empty()) e += ',';
    e += std::to_string(x);
  }
  nn::save_module(*m, path,
                  {{"seed", std::to_string(seed)},
                   {"epoch", std::to_string(epoch)},
                   {"holdout_mse", std::to_string(mse)},
                   {"elites", e},
                   {"obs_dim", std::to_string(m->obs_dim)},
                   {"act_dim", std::to_string(m->act_dim)}});
}

ProbabilisticEnsemble load_model(const CandidateSet& set, int i) {
  if (i < 0 || i >= set.size())
    throw InputError("candidate index", "in [0, " + std::to_string(set.size()) + ")", std::to_string(i));
  std::string f = set.path(i);
  std::string h = file_hash(f);
  if (h != set.candidates[i].hash)
    throw InputError(f, "content hash " + set.candidates[i].hash + " (from the manifest)",
                     "hash " + h + " (file changed?)");
  ProbabilisticEnsemble m(set.obs_dim, set.act_dim, set.model);
  auto meta = nn::load_module(*m, f);
  if (meta.count("obs_dim") && meta["obs_dim"] != std::to_string(set.obs_dim))
    throw InputError(f, "a model with obs_dim " + std::to_string(set.obs_dim), "obs_dim " + meta["obs_dim"]);
  m->eval();
  return m;
}

}  // namespace boms::dynamics
