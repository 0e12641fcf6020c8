// A Policy that records what act_states is asked (the states and their
// previous actions) and answers zeros: the tests of what FQE and the distance
// rows pass to a planner (test_mopo_fqe, test_policy_cache).
#pragma once

#include <torch/torch.h>

#include <utility>
#include <vector>

#include "rl/policy.hpp"

namespace boms::test {

class RecordingPolicy final : public rl::Policy {
 public:
  RecordingPolicy(int act_dim, bool expensive) : ad_(act_dim), expensive_(expensive) {}
  std::string kind() const override { return "planner"; }
  void reset(int, std::uint64_t) override {}
  torch::Tensor act(const torch::Tensor& obs, bool) override { return torch::zeros({obs.size(0), ad_}); }
  using rl::Policy::act_states;
  torch::Tensor act_states(const torch::Tensor& obs, const torch::Tensor& prev, bool,
                           std::uint64_t) override {
    calls.emplace_back(obs.clone(), prev.defined() ? prev.clone() : torch::Tensor());
    return torch::zeros({obs.size(0), ad_});
  }
  bool expensive() const override { return expensive_; }
  std::vector<std::pair<torch::Tensor, torch::Tensor>> calls;  // (states, previous actions or undefined)

 private:
  int ad_;
  bool expensive_;
};

}  // namespace boms::test
