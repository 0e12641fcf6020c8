// A fixed-capacity ring buffer of transitions (float32, on the device of
// nn/device.hpp), sampled uniformly into SAC batches.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <map>
#include <string>

#include "data/dataset.hpp"

namespace boms::rl {

struct Batch {
  torch::Tensor obs, act, rew, next_obs, done;  // [B, od], [B, ad], [B, 1], [B, od], [B, 1] (1 = terminal)
  int size() const { return static_cast<int>(obs.size(0)); }
};

// Concatenates batches row-wise (MOPO's real/model mixing).
Batch concat(const Batch& a, const Batch& b);
// Every transition of a dataset as one batch (done = terminals; timeouts are not terminal).
Batch dataset_batch(const data::Dataset& d);

class ReplayBuffer {
 public:
  ReplayBuffer(std::int64_t capacity, int obs_dim, int act_dim);
  void add(const double* obs, const double* act, double rew, const double* next_obs, bool terminal);
  // Adds rows of a batch (float tensors of the Batch layout).
  void add_batch(const Batch& b);
  Batch sample(int batch_size, torch::Generator& gen) const;
  // Every stored transition, in insertion order when not wrapped.
  Batch all() const;
  std::int64_t size() const { return size_; }
  std::int64_t capacity() const { return capacity_; }
  int obs_dim() const { return obs_dim_; }
  int act_dim() const { return act_dim_; }
  void save(const std::string& path) const;
  void load(const std::string& path);  // shapes must match
  // A buffer sized to the file's rows, read once.
  static ReplayBuffer from_file(const std::string& path, int obs_dim, int act_dim);
  void clear() { size_ = next_ = 0; }

 private:
  void load_tensors_(std::map<std::string, torch::Tensor> t, const std::string& path);
  std::int64_t capacity_, size_ = 0, next_ = 0;
  int obs_dim_, act_dim_;
  torch::Tensor obs_, act_, rew_, next_obs_, done_;
};

}  // namespace boms::rl
