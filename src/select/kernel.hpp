// Kernels on model distances: k(d) = outputscale * g(d / lengthscale).
#pragma once

#include <Eigen/Core>
#include <string>

namespace boms::select {

enum class KernelType {
  rbf,       // exp(-d^2 / (2 l^2)), the paper's kernel (eq. RBF)
  matern12,  // exp(-d / l), A-OPS; PD iff d is conditionally negative definite
};

struct Kernel {
  KernelType type = KernelType::rbf;
  double lengthscale = 1.0;  // l, in distance units
  double outputscale = 1.0;  // prior variance of f, in standardized return units

  double operator()(double d) const;                      // k at distance d >= 0
  Eigen::MatrixXd apply(const Eigen::MatrixXd& d) const;  // elementwise k
  bool operator==(const Kernel&) const = default;
};

KernelType parse_kernel_type(const std::string& name);  // "rbf" | "matern12"
std::string to_string(KernelType t);

}  // namespace boms::select
