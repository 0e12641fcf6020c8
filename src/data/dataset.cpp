#include "data/dataset.hpp"

#include <cmath>

#include "core/error.hpp"

namespace boms::data {

void Dataset::append(const Dataset& o) {
  if (size() == 0 && (obs_dim == 0 || (obs_dim == o.obs_dim && act_dim == o.act_dim))) {
    auto meta = metadata;
    *this = o;
    metadata.insert(meta.begin(), meta.end());
    return;
  }
  require(o.obs_dim == obs_dim && o.act_dim == act_dim, "Dataset::append",
          "dims " + std::to_string(obs_dim) + "/" + std::to_string(act_dim),
          std::to_string(o.obs_dim) + "/" + std::to_string(o.act_dim));
  auto cat = [](auto& a, const auto& b) { a.insert(a.end(), b.begin(), b.end()); };
  cat(observations, o.observations);
  cat(actions, o.actions);
  cat(next_observations, o.next_observations);
  cat(rewards, o.rewards);
  cat(terminals, o.terminals);
  cat(timeouts, o.timeouts);
  if (has_infos() && o.has_infos() && nq == o.nq && nv == o.nv) {
    cat(qpos, o.qpos);
    cat(qvel, o.qvel);
  } else {
    qpos.clear();
    qvel.clear();
    nq = nv = 0;
  }
  if (has_mocap() && o.has_mocap() && nmocap == o.nmocap) {
    cat(mocap, o.mocap);
  } else {
    mocap.clear();
    nmocap = 0;
  }
}

Dataset Dataset::head(std::int64_t n) const {
  n = std::min(n, size());
  Dataset d;
  d.obs_dim = obs_dim;
  d.act_dim = act_dim;
  d.nq = nq;
  d.nv = nv;
  d.metadata = metadata;
  auto take = [n](const auto& v, int w) {
    return std::vector<typename std::decay_t<decltype(v)>::value_type>(v.begin(), v.begin() + n * w);
  };
  d.observations = take(observations, obs_dim);
  d.actions = take(actions, act_dim);
  d.next_observations = take(next_observations, obs_dim);
  d.rewards = take(rewards, 1);
  d.terminals = take(terminals, 1);
  d.timeouts = take(timeouts, 1);
  if (has_infos()) {
    d.qpos = take(qpos, nq);
    d.qvel = take(qvel, nv);
  }
  d.nmocap = nmocap;
  if (has_mocap()) d.mocap = take(mocap, 7 * nmocap);
  return d;
}

void Dataset::validate(const std::string& where) const {
  const std::int64_t n = size();
  auto len = [&](const char* key, std::size_t got, std::int64_t width) {
    if (static_cast<std::int64_t>(got) != n * width)
      throw InputError(
          where + ": " + key,
          std::to_string(n) + " rows (as many as observations) of width " + std::to_string(width),
          std::to_string(width ? got / width : got) + " rows");
  };
  len("observations", observations.size(), obs_dim);
  len("actions", actions.size(), act_dim);
  len("next_observations", next_observations.size(), obs_dim);
  len("terminals", terminals.size(), 1);
  len("timeouts", timeouts.size(), 1);
  if (has_infos()) {
    len("infos/qpos", qpos.size(), nq);
    len("infos/qvel", qvel.size(), nv);
  }
  if (has_mocap()) len("infos/mocap", mocap.size(), 7 * nmocap);
  auto finite = [&](const char* key, const std::vector<float>& v, int width) {
    for (std::size_t i = 0; i < v.size(); ++i)
      if (!std::isfinite(v[i]))
        throw InputError(
            where + ": " + key + " row " + std::to_string(i / width) + " column " + std::to_string(i % width),
            "a finite number", std::to_string(v[i]));
  };
  finite("observations", observations, obs_dim);
  finite("actions", actions, act_dim);
  finite("next_observations", next_observations, obs_dim);
  finite("rewards", rewards, 1);
  if (has_infos()) {
    finite("infos/qpos", qpos, nq);
    finite("infos/qvel", qvel, nv);
  }
  if (has_mocap()) finite("infos/mocap", mocap, 7 * nmocap);
}

EpisodeSummary summarize(const Dataset& d) {
  EpisodeSummary s;
  s.transitions = d.size();
  std::vector<double> returns;
  std::vector<int> lengths;
  double ret = 0;
  int len = 0;
  for (std::int64_t i = 0; i < d.size(); ++i) {
    ret += d.rewards[i];
    ++len;
    if (d.terminals[i] || d.timeouts[i]) {
      returns.push_back(ret);
      lengths.push_back(len);
      if (d.terminals[i]) ++s.terminated;
      ret = 0;
      len = 0;
    }
  }
  s.episodes = static_cast<int>(returns.size());
  if (s.episodes == 0) return s;
  double sum = 0, sq = 0, lsum = 0;
  s.min_return = returns[0];
  s.max_return = returns[0];
  for (std::size_t k = 0; k < returns.size(); ++k) {
    sum += returns[k];
    lsum += lengths[k];
    s.min_return = std::min(s.min_return, returns[k]);
    s.max_return = std::max(s.max_return, returns[k]);
  }
  s.mean_return = sum / s.episodes;
  for (double r : returns) sq += (r - s.mean_return) * (r - s.mean_return);
  s.std_return = std::sqrt(sq / s.episodes);
  s.mean_length = lsum / s.episodes;
  return s;
}

Dataset qlearning_view(const Dataset& d) {
  Dataset q;
  q.obs_dim = d.obs_dim;
  q.act_dim = d.act_dim;
  q.metadata = d.metadata;
  for (std::int64_t i = 0; i < d.size(); ++i) {
    if (d.timeouts[i]) continue;
    q.observations.insert(q.observations.end(), d.observations.begin() + i * d.obs_dim,
                          d.observations.begin() + (i + 1) * d.obs_dim);
    q.next_observations.insert(q.next_observations.end(), d.next_observations.begin() + i * d.obs_dim,
                               d.next_observations.begin() + (i + 1) * d.obs_dim);
    q.actions.insert(q.actions.end(), d.actions.begin() + i * d.act_dim,
                     d.actions.begin() + (i + 1) * d.act_dim);
    q.rewards.push_back(d.rewards[i]);
    q.terminals.push_back(d.terminals[i]);
    q.timeouts.push_back(0);
  }
  return q;
}

}  // namespace boms::data
