#include "select/kernel.hpp"

#include <cmath>

#include "core/error.hpp"

namespace boms::select {

double Kernel::operator()(double d) const {
  double r = d / lengthscale;
  switch (type) {
    case KernelType::rbf:
      return outputscale * std::exp(-0.5 * r * r);
    case KernelType::matern12:
      return outputscale * std::exp(-r);
  }
  return 0.0;
}

Eigen::MatrixXd Kernel::apply(const Eigen::MatrixXd& d) const {
  // A plain loop over std::exp: on x86-64 without AVX it is ~1.4x faster than
  // Eigen's packet exp (measured at 30 x 150, the refactor's size), and the
  // exp is most of a refactor (docs/SELECTION.md, "From Python").
  Eigen::MatrixXd k(d.rows(), d.cols());
  const double* in = d.data();
  double* out = k.data();
  const Eigen::Index size = d.size();
  if (type == KernelType::rbf) {
    const double a = -0.5 / (lengthscale * lengthscale);
    for (Eigen::Index i = 0; i < size; ++i) out[i] = outputscale * std::exp(a * in[i] * in[i]);
  } else {
    const double a = -1.0 / lengthscale;
    for (Eigen::Index i = 0; i < size; ++i) out[i] = outputscale * std::exp(a * in[i]);
  }
  return k;
}

KernelType parse_kernel_type(const std::string& name) {
  if (name == "rbf") return KernelType::rbf;
  if (name == "matern12") return KernelType::matern12;
  throw InputError("kernel", "one of rbf, matern12", "'" + name + "'");
}

std::string to_string(KernelType t) { return t == KernelType::rbf ? "rbf" : "matern12"; }

}  // namespace boms::select
