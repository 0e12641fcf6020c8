// What `boms select` needs from candidate models: a model-backed session's
// distance rows and the policies to deploy. boms-full implements it
// (cmd_select_models.cpp, LibTorch); the light `boms` (light_models.cpp)
// throws NeedsFullBinary, and its main hands the same command line to
// boms-full (nothing is written before a model is needed, or what was
// written is what boms-full does again: a journaled ask is stable).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

#include "session/session.hpp"

namespace boms::cli {

class ModelBackend {
 public:
  virtual ~ModelBackend() = default;
  virtual Eigen::VectorXd row(int candidate, std::uint64_t stream) = 0;  // d(M_c, .) under pi_c
  virtual std::string policy_file(int candidate) = 0;                    // trains it if needed
};

// nullptr for a session without model distances.
std::unique_ptr<ModelBackend> model_backend(const session::Session& s);
// `select init --candidates` without --distances: the profile must load.
void check_model_profile(const std::string& profile);

// Thrown by the light binary where models are needed.
struct NeedsFullBinary : std::runtime_error {
  NeedsFullBinary() : std::runtime_error("needs boms-full") {}
};

}  // namespace boms::cli
