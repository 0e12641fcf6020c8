#include "rl/actor_file.hpp"

#include <algorithm>
#include <limits>
#include <memory>
#include <sstream>

#include "core/error.hpp"
#include "nn/device_tensor.hpp"
#include "nn/layers.hpp"
#include "nn/serialize.hpp"
#include "rl/policy.hpp"

namespace boms::rl {

namespace {
int meta_int(const std::string& v, const std::string& where) {
  std::size_t used = 0;
  int x = 0;
  try {
    x = std::stoi(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (v.empty() || used != v.size() || x < 1 || x > 1000000)
    throw InputError(where, "a positive integer", "'" + v + "'");
  return x;
}
}  // namespace

nn::TanhGaussianActor load_actor_file(const std::string& path, int od, int ad) {
  auto meta = nn::read_metadata(path);
  if (meta.count("obs_dim") && meta_int(meta["obs_dim"], path + ": metadata obs_dim") != od)
    throw InputError(path, "an actor for observations of width " + std::to_string(od),
                     "width " + meta["obs_dim"]);
  if (meta.count("act_dim") && meta_int(meta["act_dim"], path + ": metadata act_dim") != ad)
    throw InputError(path, "an actor for actions of width " + std::to_string(ad), "width " + meta["act_dim"]);
  std::vector<int> hidden{256, 256};
  if (meta.count("hidden")) {
    hidden.clear();
    std::stringstream ss(meta["hidden"]);
    std::string x;
    while (std::getline(ss, x, ',')) hidden.push_back(meta_int(x, path + ": metadata hidden"));
    if (hidden.empty() || hidden.size() > 64)
      throw InputError(path + ": metadata hidden", "1 to 64 layer widths", "'" + meta["hidden"] + "'");
  }
  nn::TanhGaussianActor a(od, ad, hidden);
  nn::to_device(*a);
  nn::load_module(*a, path);
  return a;
}

envs::BatchPolicy actor_file_policy(const std::string& path, int obs_dim, int act_dim, bool deterministic,
                                    std::uint64_t seed) {
  return actor_policy(load_actor_file(path, obs_dim, act_dim), deterministic,
                      std::make_shared<torch::Generator>(nn::make_generator(seed)));
}

double actor_max_abs_diff(const std::string& a, const std::string& b, int od, int ad) {
  auto x = load_actor_file(a, od, ad), y = load_actor_file(b, od, ad);
  auto px = x->parameters(), py = y->parameters();
  if (px.size() != py.size()) return std::numeric_limits<double>::infinity();
  double m = 0;
  for (std::size_t k = 0; k < px.size(); ++k) {
    if (!px[k].sizes().equals(py[k].sizes())) return std::numeric_limits<double>::infinity();
    m = std::max(m, (px[k] - py[k]).abs().max().item<double>());
  }
  return m;
}

void reseal_actor_file(const std::string& path) {
  auto meta = nn::read_metadata(path);
  for (const char* k : {"obs_dim", "act_dim"})
    if (!meta.count(k))
      throw InputError(path, std::string("an actor file with metadata '") + k + "'", "none");
  auto actor = load_actor_file(path, std::stoi(meta["obs_dim"]), std::stoi(meta["act_dim"]));
  nn::save_module(*actor, path, meta);
}

}  // namespace boms::rl
