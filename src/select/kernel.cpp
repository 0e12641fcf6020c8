#include "select/kernel.hpp"

#include <cmath>

#include "core/error.hpp"

namespace boms::select {

double Kernel::operator()(double d) const {
  double r = d / lengthscale;
  switch (type) {
    case KernelType::rbf: return outputscale * std::exp(-0.5 * r * r);
    case KernelType::matern12: return outputscale * std::exp(-r);
  }
  return 0.0;
}

Eigen::MatrixXd Kernel::apply(const Eigen::MatrixXd& d) const {
  if (type == KernelType::rbf)
    return outputscale * (-0.5 / (lengthscale * lengthscale) * d.array().square()).exp().matrix();
  return outputscale * (-d.array() / lengthscale).exp().matrix();
}

KernelType parse_kernel_type(const std::string& name) {
  if (name == "rbf") return KernelType::rbf;
  if (name == "matern12") return KernelType::matern12;
  throw InputError("kernel", "one of rbf, matern12", "'" + name + "'");
}

std::string to_string(KernelType t) { return t == KernelType::rbf ? "rbf" : "matern12"; }

}  // namespace boms::select
