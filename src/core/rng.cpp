#include "core/rng.hpp"

#include <numeric>
#include <stdexcept>
#include <string>

#include "core/hash.hpp"

namespace boms::core {

std::uint64_t mix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

namespace {
std::uint64_t hash_name(std::string_view s) { return fnv1a(s); }  // stable across platforms
}  // namespace

Rng::Rng(std::uint64_t seed) : seed_(seed), engine_(mix64(seed)) {}

Rng Rng::derive(std::string_view name) const { return Rng(mix64(seed_ ^ hash_name(name))); }

Rng Rng::derive(std::string_view name, std::uint64_t index) const {
  return Rng(mix64(mix64(seed_ ^ hash_name(name)) + index));
}

namespace {
void require_form(const Stream& s, Stream::Form f) {
  if (s.form != f)
    throw std::logic_error("seed stream '" + std::string(s.name) + "' derived in another form");
}
}  // namespace

Rng Rng::derive(const Stream& s) const {
  require_form(s, Stream::Form::plain);
  return derive(s.name);
}
Rng Rng::derive(const Stream& s, std::uint64_t index) const {
  require_form(s, Stream::Form::indexed);
  return derive(s.name, index);
}
Rng Rng::derive(const Stream& s, std::string_view suffix) const {
  require_form(s, Stream::Form::suffixed);
  return derive(std::string(s.name) + std::string(suffix));
}

const std::vector<Stream>& all_streams() {
  namespace k = streams;
  static const std::vector<Stream> all = {k::select,
                                          k::selector,
                                          k::fit,
                                          k::bank_trial,
                                          k::returns,
                                          k::premise_shuffle,
                                          k::distance_states,
                                          k::distance,
                                          k::oracle_distance,
                                          k::bank_row,
                                          k::fixed_policy_distance,
                                          k::fixed_policy_rollout,
                                          k::fixed_policy_row,
                                          k::evaluation,
                                          k::episode,
                                          k::eval,
                                          k::policy_shared,
                                          k::mopo_policy,
                                          k::planner_prior,
                                          k::planner_noise,
                                          k::row,
                                          k::finetune_base,
                                          k::fqe_rows,
                                          k::fqe_actions,
                                          k::influence_states,
                                          k::influence_noise,
                                          k::rambo_adversary,
                                          k::rambo_holdout,
                                          k::rambo_start,
                                          k::online,
                                          k::dynamics,
                                          k::model_check_sample,
                                          k::model_check_episode,
                                          k::model_check_from_data,
                                          k::data,
                                          k::dataset_actions,
                                          k::demonstrator,
                                          k::cloned_demos,
                                          k::cloned_bc_init,
                                          k::cloned_bc,
                                          k::cloned_actions,
                                          k::cloned_rollouts,
                                          k::replay_actions,
                                          k::replay_uniform,
                                          k::collect,
                                          k::resets,
                                          k::env_random_policy,
                                          k::env_policy_noise,
                                          k::env_action_noise,
                                          k::problem,
                                          k::boms,
                                          k::random};
  return all;
}

std::uint64_t stream_seed(std::uint64_t seed, const Stream& s) { return Rng(seed).derive(s).seed(); }
std::uint64_t stream_seed(std::uint64_t seed, const Stream& s, std::uint64_t index) {
  return Rng(seed).derive(s, index).seed();
}

std::uint64_t stream_seed(std::uint64_t seed, std::string_view name) { return Rng(seed).derive(name).seed(); }
std::uint64_t stream_seed(std::uint64_t seed, std::string_view name, std::uint64_t index) {
  return Rng(seed).derive(name, index).seed();
}

double Rng::uniform() { return std::uniform_real_distribution<double>(0.0, 1.0)(engine_); }
double Rng::uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(engine_); }
double Rng::normal() { return normal_(engine_); }
int Rng::integer(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(engine_); }

std::vector<int> Rng::permutation(int n) {
  std::vector<int> p(n);
  std::iota(p.begin(), p.end(), 0);
  for (int i = n - 1; i > 0; --i) std::swap(p[i], p[integer(0, i)]);
  return p;
}

}  // namespace boms::core
