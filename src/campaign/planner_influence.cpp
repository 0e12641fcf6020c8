#include "campaign/planner_influence.hpp"

#include <torch/torch.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "nn/device_tensor.hpp"
#include "rl/planner.hpp"

namespace boms::campaign {

namespace {

// Data rows that continue an episode, `n` of them drawn without replacement
// (all of them when there are fewer): their observations and previous actions
// (rl::previous_actions, what the prior is trained on).
void draw_states(const data::Dataset& d, int n, std::uint64_t seed, torch::Tensor& obs, torch::Tensor& prev) {
  const auto cont = rl::continues_previous(d);
  std::vector<std::int64_t> rows;
  for (std::int64_t t = 1; t < d.size(); ++t)
    if (cont[t]) rows.push_back(t);
  if (rows.empty()) throw InputError("dataset", "rows that continue an episode", "none");
  core::Rng rng = core::Rng(seed).derive(core::streams::influence_states);
  const auto perm = rng.permutation(static_cast<int>(rows.size()));
  const auto B = std::min<std::int64_t>(n, static_cast<std::int64_t>(rows.size()));
  std::vector<std::int64_t> picked;
  for (std::int64_t b = 0; b < B; ++b) picked.push_back(rows[perm[b]]);
  const auto idx = torch::tensor(picked, torch::kLong);
  auto all =
      torch::from_blob(const_cast<float*>(d.observations.data()), {d.size(), d.obs_dim}, torch::kFloat);
  obs = all.index_select(0, idx).clone();
  prev = rl::previous_actions(d).index_select(0, nn::to_device(idx));
}

// The generators of draw r: row b's from stream "row" b of "influence-noise" r.
std::vector<torch::Generator> draw_noise(std::uint64_t seed, int r, std::int64_t rows) {
  return rl::row_generators(
      core::Rng(seed).derive(core::streams::influence_noise, static_cast<std::uint64_t>(r)), rows);
}

double rms(const torch::Tensor& x) { return std::sqrt(x.pow(2).mean().item<double>()); }

}  // namespace

PlannerInfluence planner_influence(const std::vector<std::shared_ptr<rl::Policy>>& planners,
                                   const std::vector<int>& ids, const data::Dataset& data, int states,
                                   std::uint64_t seed) {
  torch::NoGradGuard ng;
  require(planners.size() == ids.size(), "planner influence", "one candidate id per planner",
          std::to_string(ids.size()) + " ids for " + std::to_string(planners.size()) + " planners");
  if (planners.size() < 2)
    throw InputError("planner influence", "the policies of at least two candidates",
                     std::to_string(planners.size()));
  if (states < 1) throw InputError("--states", "at least 1", std::to_string(states));
  torch::Tensor obs, prev;
  draw_states(data, states, seed, obs, prev);
  obs = nn::to_device(obs);
  prev = nn::to_device(prev);
  PlannerInfluence out;
  out.states = static_cast<int>(obs.size(0));
  // [draw][candidate] first actions [B, ad], and each draw's equal-weight plan.
  std::vector<std::vector<torch::Tensor>> act(out.draws);
  for (std::size_t k = 0; k < planners.size(); ++k) {
    auto* p = dynamic_cast<rl::MppiPlanner*>(planners[k].get());
    if (!p)
      throw InputError("candidate " + std::to_string(ids[k]) + "'s policy",
                       "a planner ([policy] method = planner)", "a " + planners[k]->kind() + " policy");
    out.population = p->population();
    const auto prior = p->prior()->prior_action(obs, prev);
    CandidateInfluence c;
    c.candidate = ids[k];
    torch::Tensor move2 = torch::zeros({}), gap2 = torch::zeros({});
    for (int r = 0; r < out.draws; ++r) {
      auto gens = draw_noise(seed, r, out.states);
      rl::PlanDetail detail;
      const auto a = p->plan(obs, prev, torch::Tensor(), gens, &detail).select(1, 0);
      act[r].push_back(a);
      move2 = move2 + (a - detail.uniform.select(1, 0)).pow(2).mean() / out.draws;
      gap2 = gap2 + (a - prior).pow(2).mean() / out.draws;
      c.ess += (1.0 / detail.weights.pow(2).sum(1)).mean().item<double>() / p->population() / out.draws;
    }
    {
      auto gens = draw_noise(seed, 0, out.states);
      c.zero_prev_gap =
          rms(p->plan(obs, torch::zeros_like(prev), torch::Tensor(), gens).select(1, 0) - act[0].back());
    }
    c.move = std::sqrt(move2.item<double>());
    c.prior_gap = std::sqrt(gap2.item<double>());
    c.noise = rms(act[0].back() - act[1].back()) / std::sqrt(2.0);
    out.candidates.push_back(c);
  }
  double between2 = 0, move2 = 0, gap2 = 0, noise2 = 0, zero2 = 0;
  const auto C = static_cast<std::int64_t>(planners.size());
  auto d2 = torch::zeros({C, C}, torch::kFloat64);
  for (int r = 0; r < out.draws; ++r) {
    const auto A = torch::stack(act[r]).to(torch::kCPU, torch::kFloat64);  // [C, B, ad]
    between2 += A.var(0, /*unbiased=*/true).mean().item<double>() / out.draws;
    const auto flat = A.reshape({C, -1});
    d2 += torch::cdist(flat, flat).pow(2) / flat.size(1) / out.draws;  // mean squared gap per entry
  }
  d2 = d2.clamp_min(0).sqrt();
  out.action_distance.assign(C, std::vector<double>(C, 0.0));
  for (std::int64_t k = 0; k < C; ++k)
    for (std::int64_t l = 0; l < C; ++l) out.action_distance[k][l] = k == l ? 0.0 : d2[k][l].item<double>();
  for (const auto& c : out.candidates) {
    const double n = static_cast<double>(out.candidates.size());
    noise2 += c.noise * c.noise / n;
    move2 += c.move * c.move / n;
    gap2 += c.prior_gap * c.prior_gap / n;
    out.ess += c.ess / n;
    zero2 += c.zero_prev_gap * c.zero_prev_gap / n;
  }
  out.between = std::sqrt(between2);
  out.noise = std::sqrt(noise2);
  out.move = std::sqrt(move2);
  out.prior_gap = std::sqrt(gap2);
  out.zero_prev_gap = std::sqrt(zero2);
  out.model_share = between2 + noise2 > 0 ? between2 / (between2 + noise2) : 0.0;
  return out;
}

std::string influence_table(const PlannerInfluence& r) {
  std::string s;
  char line[256];
  std::snprintf(line, sizeof line, "%9s %8s %8s %9s %8s %9s\n", "candidate", "move", "noise", "prior_gap",
                "ess", "zero_prev");
  s += line;
  for (const auto& c : r.candidates) {
    std::snprintf(line, sizeof line, "%9d %8.4f %8.4f %9.4f %8.3f %9.4f\n", c.candidate, c.move, c.noise,
                  c.prior_gap, c.ess, c.zero_prev_gap);
    s += line;
  }
  std::snprintf(line, sizeof line,
                "# %zu planners at %d data states, %d draws, population %d: actions differ between "
                "candidates by %.4f (SD), between draws by %.4f: model share %.3f\n",
                r.candidates.size(), r.states, r.draws, r.population, r.between, r.noise, r.model_share);
  s += line;
  std::snprintf(line, sizeof line,
                "# the model's scores move the action by %.4f (RMS) from the equal-weight plan; plans lie "
                "%.4f from the prior's action; effective sample size %.3f of the population\n",
                r.move, r.prior_gap, r.ess);
  s += line;
  std::snprintf(line, sizeof line,
                "# with a previous action of 0 (as at a state whose previous action is not known) the action "
                "moves by %.4f\n",
                r.zero_prev_gap);
  s += line;
  return s;
}

std::string influence_json(const PlannerInfluence& r, const std::string& command) {
  nlohmann::ordered_json j;
  j["command"] = command;
  j["states"] = r.states;
  j["draws"] = r.draws;
  j["population"] = r.population;
  j["between"] = r.between;
  j["noise"] = r.noise;
  j["model_share"] = r.model_share;
  j["move"] = r.move;
  j["prior_gap"] = r.prior_gap;
  j["ess"] = r.ess;
  j["zero_prev_gap"] = r.zero_prev_gap;
  j["action_distance"] = r.action_distance;
  auto& cs = j["candidates"] = nlohmann::ordered_json::array();
  for (const auto& c : r.candidates)
    cs.push_back({{"candidate", c.candidate},
                  {"move", c.move},
                  {"noise", c.noise},
                  {"prior_gap", c.prior_gap},
                  {"ess", c.ess},
                  {"zero_prev_gap", c.zero_prev_gap}});
  return j.dump(1) + "\n";
}

}  // namespace boms::campaign
