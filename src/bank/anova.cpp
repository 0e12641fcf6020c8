#include "bank/anova.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "core/error.hpp"

namespace boms::bank {

namespace {

// The continued fraction of I_x(a, b) (modified Lentz), convergent for
// x < (a + 1) / (a + b + 2); the caller uses the symmetry otherwise.
double beta_fraction(double a, double b, double x) {
  constexpr double tiny = 1e-300, eps = 1e-15;
  double c = 1.0, d = 1.0 - (a + b) * x / (a + 1.0);
  d = 1.0 / (std::abs(d) < tiny ? tiny : d);
  double h = d;
  for (int m = 1; m <= 10000; ++m) {
    for (int odd = 0; odd < 2; ++odd) {
      // d_{2m} = m (b - m) x / ((a + 2m - 1)(a + 2m)); d_{2m+1} = -(a + m)(a + b + m) x / ((a + 2m)(a + 2m +
      // 1))
      const double num = odd ? -(a + m) * (a + b + m) * x / ((a + 2 * m) * (a + 2 * m + 1))
                             : m * (b - m) * x / ((a + 2 * m - 1) * (a + 2 * m));
      d = 1.0 + num * d;
      d = 1.0 / (std::abs(d) < tiny ? tiny : d);
      c = 1.0 + num / c;
      if (std::abs(c) < tiny) c = tiny;
      const double step = c * d;
      h *= step;
      if (odd && std::abs(step - 1.0) < eps) return h;
    }
  }
  return h;  // not reached for the arguments a bank gives (df up to millions)
}

}  // namespace

double incomplete_beta(double a, double b, double x) {
  require(a > 0 && b > 0, "incomplete beta", "a > 0 and b > 0", std::to_string(a) + ", " + std::to_string(b));
  require(x >= 0 && x <= 1, "incomplete beta", "x in [0, 1]", std::to_string(x));
  if (x == 0 || x == 1) return x;
  const double log_front =
      std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x);
  if (x < (a + 1) / (a + b + 2)) return std::exp(log_front) * beta_fraction(a, b, x) / a;
  return 1.0 - std::exp(log_front) * beta_fraction(b, a, 1.0 - x) / b;
}

double f_upper_tail(double f, double d1, double d2) {
  if (!(f > 0)) return 1.0;
  if (std::isinf(f)) return 0.0;
  return incomplete_beta(d2 / 2, d1 / 2, d2 / (d2 + d1 * f));
}

std::optional<CandidateAnova> candidate_anova(const Bank& b) {
  if (b.n() < 2) return std::nullopt;
  double total = 0, grand = 0, ss_between = 0, ss_within = 0;
  for (const auto& c : b.candidates) {
    total += static_cast<double>(c.returns.size());
    for (double r : c.returns) grand += r;
  }
  grand /= total;
  for (const auto& c : b.candidates) {
    const double m = c.true_value();
    ss_between += static_cast<double>(c.returns.size()) * (m - grand) * (m - grand);
    for (double r : c.returns) ss_within += (r - m) * (r - m);
  }
  CandidateAnova a;
  a.df1 = b.n() - 1;
  a.df2 = static_cast<int>(total) - b.n();
  if (a.df2 < 1 || !(ss_within > 0)) return std::nullopt;
  a.f = (ss_between / a.df1) / (ss_within / a.df2);
  a.p = f_upper_tail(a.f, a.df1, a.df2);
  a.reliability = 1.0 - 1.0 / a.f;
  return a;
}

}  // namespace boms::bank
