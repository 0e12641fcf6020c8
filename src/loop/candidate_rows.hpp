// The model side of a model-backed selection session, without LibTorch in the
// header: rows d(M_c, .) under candidate c's own policy (loop::DistanceRows),
// each policy trained into the policy cache when missing (loop::PolicyCache).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>

namespace boms::loop {

class CandidateRows {
 public:
  // expected_n: the session's candidate count (InputError when the manifest changed).
  CandidateRows(const std::string& manifest, const std::string& dataset, const std::string& profile,
                const std::string& kind, const std::string& policies_dir, std::uint64_t seed, int expected_n);
  ~CandidateRows();
  Eigen::VectorXd row(int candidate,
                      std::uint64_t t);    // d(M_c, .) under pi_c at iteration t: stream ("distance", t)
  std::string policy_file(int candidate);  // trains it if needed

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace boms::loop
