#include "rl/replay_buffer.hpp"

#include "core/error.hpp"
#include "nn/device_tensor.hpp"
#include "nn/serialize.hpp"

namespace boms::rl {

Batch concat(const Batch& a, const Batch& b) {
  return {torch::cat({a.obs, b.obs}), torch::cat({a.act, b.act}), torch::cat({a.rew, b.rew}),
          torch::cat({a.next_obs, b.next_obs}), torch::cat({a.done, b.done})};
}

Batch dataset_batch(const data::Dataset& d) {
  const auto n = d.size();
  auto f = [](const std::vector<float>& v, std::int64_t rows, std::int64_t cols) {
    return nn::to_device(torch::from_blob(const_cast<float*>(v.data()), {rows, cols}, torch::kFloat).clone());
  };
  std::vector<float> done(d.terminals.begin(), d.terminals.end());
  return {f(d.observations, n, d.obs_dim), f(d.actions, n, d.act_dim), f(d.rewards, n, 1),
          f(d.next_observations, n, d.obs_dim), f(done, n, 1)};
}

ReplayBuffer::ReplayBuffer(std::int64_t cap, int od, int ad) : capacity_(cap), obs_dim_(od), act_dim_(ad) {
  require(cap > 0, "ReplayBuffer", "capacity > 0", std::to_string(cap));
  // On the device, so that model rollouts append and minibatches are drawn there.
  obs_ = torch::zeros({cap, od}, nn::options());
  act_ = torch::zeros({cap, ad}, nn::options());
  rew_ = torch::zeros({cap, 1}, nn::options());
  next_obs_ = torch::zeros({cap, od}, nn::options());
  done_ = torch::zeros({cap, 1}, nn::options());
}

void ReplayBuffer::add(const double* o, const double* a, double r, const double* no, bool terminal) {
  if (!obs_.is_cpu()) {  // one host row, copied into the device storage
    auto row = [](const double* v, int n) {
      return torch::from_blob(const_cast<double*>(v), {1, n}, torch::kDouble).to(torch::kFloat);
    };
    const double rd[2] = {r, terminal ? 1.0 : 0.0};
    add_batch({row(o, obs_dim_), row(a, act_dim_), row(rd, 1), row(no, obs_dim_), row(rd + 1, 1)});
    return;
  }
  float* po = obs_.data_ptr<float>() + next_ * obs_dim_;
  float* pn = next_obs_.data_ptr<float>() + next_ * obs_dim_;
  float* pa = act_.data_ptr<float>() + next_ * act_dim_;
  for (int i = 0; i < obs_dim_; ++i) {
    po[i] = static_cast<float>(o[i]);
    pn[i] = static_cast<float>(no[i]);
  }
  for (int i = 0; i < act_dim_; ++i) pa[i] = static_cast<float>(a[i]);
  rew_.data_ptr<float>()[next_] = static_cast<float>(r);
  done_.data_ptr<float>()[next_] = terminal ? 1.0f : 0.0f;
  next_ = (next_ + 1) % capacity_;
  size_ = std::min(size_ + 1, capacity_);
}

void ReplayBuffer::add_batch(const Batch& b) {
  const std::int64_t n = b.obs.size(0);
  if (n == 0) return;
  if (n >= capacity_) {  // keep the last `capacity` rows
    auto tail = [&](const torch::Tensor& t) { return t.narrow(0, n - capacity_, capacity_); };
    obs_.copy_(tail(b.obs));
    act_.copy_(tail(b.act));
    rew_.copy_(tail(b.rew));
    next_obs_.copy_(tail(b.next_obs));
    done_.copy_(tail(b.done));
    size_ = capacity_;
    next_ = 0;
    return;
  }
  std::int64_t first = std::min(n, capacity_ - next_);
  auto put = [&](torch::Tensor& dst, const torch::Tensor& src) {
    dst.narrow(0, next_, first).copy_(src.narrow(0, 0, first));
    if (first < n) dst.narrow(0, 0, n - first).copy_(src.narrow(0, first, n - first));
  };
  put(obs_, b.obs);
  put(act_, b.act);
  put(rew_, b.rew);
  put(next_obs_, b.next_obs);
  put(done_, b.done);
  next_ = (next_ + n) % capacity_;
  size_ = std::min(size_ + n, capacity_);
}

Batch ReplayBuffer::sample(int b, torch::Generator& gen) const {
  require(size_ > 0, "ReplayBuffer::sample", "a non-empty buffer", "0 transitions");
  auto idx = nn::randint(size_, {b}, gen, obs_.device());
  return {obs_.index_select(0, idx), act_.index_select(0, idx), rew_.index_select(0, idx),
          next_obs_.index_select(0, idx), done_.index_select(0, idx)};
}

Batch ReplayBuffer::all() const {
  return {obs_.narrow(0, 0, size_), act_.narrow(0, 0, size_), rew_.narrow(0, 0, size_),
          next_obs_.narrow(0, 0, size_), done_.narrow(0, 0, size_)};
}

void ReplayBuffer::save(const std::string& path) const {
  nn::save_tensors({{"obs", obs_.narrow(0, 0, size_)},
                    {"act", act_.narrow(0, 0, size_)},
                    {"rew", rew_.narrow(0, 0, size_)},
                    {"next_obs", next_obs_.narrow(0, 0, size_)},
                    {"done", done_.narrow(0, 0, size_)},
                    {"cursor", torch::tensor({next_, capacity_}, torch::kLong)}},
                   path);
}

ReplayBuffer ReplayBuffer::from_file(const std::string& path, int od, int ad) {
  auto t = nn::load_tensors(path);
  if (!t.count("obs")) throw InputError(path, "a replay buffer with tensor 'obs'", "it missing");
  ReplayBuffer b(std::max<std::int64_t>(t.at("obs").size(0), 1), od, ad);
  b.load_tensors_(t, path);
  return b;
}

void ReplayBuffer::load(const std::string& path) { load_tensors_(nn::load_tensors(path), path); }

void ReplayBuffer::load_tensors_(std::map<std::string, torch::Tensor> t, const std::string& path) {
  for (const char* k : {"obs", "act", "rew", "next_obs", "done", "cursor"})
    if (!t.count(k))
      throw InputError(path, std::string("a replay buffer with tensor '") + k + "'", "it missing");
  auto n = t["obs"].size(0);
  if (t["obs"].size(1) != obs_dim_ || t["act"].size(1) != act_dim_ || n > capacity_)
    throw InputError(path,
                     "a replay buffer with obs_dim " + std::to_string(obs_dim_) + ", act_dim " +
                         std::to_string(act_dim_) + " and at most " + std::to_string(capacity_) + " rows",
                     "obs_dim " + std::to_string(t["obs"].size(1)) + ", act_dim " +
                         std::to_string(t["act"].size(1)) + ", " + std::to_string(n) + " rows");
  // A full ring (n rows at the saved capacity) holds its oldest row at the
  // cursor. Loaded into the same capacity it stays a ring; into a larger one
  // (a run resumed with more total steps) it is unrolled into time order, so
  // new rows go after the newest instead of over the oldest.
  const auto cursor = t["cursor"];
  const std::int64_t at = cursor[0].item<std::int64_t>();
  const std::int64_t saved_cap = cursor.numel() > 1 ? cursor[1].item<std::int64_t>() : n;
  const bool full_ring = n == saved_cap && n > 0;
  const std::int64_t shift = full_ring && capacity_ > n ? at % n : 0;
  auto put = [&](torch::Tensor& dst, const torch::Tensor& src) {
    dst.narrow(0, 0, n).copy_(
        shift == 0 ? src : torch::cat({src.narrow(0, shift, n - shift), src.narrow(0, 0, shift)}));
  };
  put(obs_, t["obs"]);
  put(act_, t["act"]);
  put(rew_, t["rew"]);
  put(next_obs_, t["next_obs"]);
  put(done_, t["done"]);
  size_ = n;
  next_ = full_ring && capacity_ == n ? at % capacity_ : n % capacity_;
}

}  // namespace boms::rl
