#include "bank/anova.hpp"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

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

namespace {

// Sums of squares of the stored returns: between candidates, between episodes
// (paired banks only), and the rest.
struct Squares {
  double candidates = 0, episodes = 0, residual = 0, total_returns = 0;
};

Squares squares(const Bank& b, bool paired) {
  Squares q;
  double grand = 0;
  for (const auto& c : b.candidates) {
    q.total_returns += static_cast<double>(c.returns.size());
    for (double r : c.returns) grand += r;
  }
  grand /= q.total_returns;
  for (const auto& c : b.candidates) {
    const double m = c.true_value();
    q.candidates += static_cast<double>(c.returns.size()) * (m - grand) * (m - grand);
    for (double r : c.returns) q.residual += (r - m) * (r - m);
  }
  if (paired) {  // take the episodes' effect out of the residual
    const std::size_t m = b.candidates[0].returns.size();
    for (std::size_t k = 0; k < m; ++k) {
      double e = 0;
      for (const auto& c : b.candidates) e += c.returns[k];
      e /= b.n();
      q.episodes += b.n() * (e - grand) * (e - grand);
    }
    q.residual -= q.episodes;
  }
  return q;
}

}  // namespace

bool paired_returns(const Bank& b) {
  const auto it = b.built_with.find("evaluation_seeds");
  if (it == b.built_with.end() || it->second != "shared") return false;
  for (const auto& c : b.candidates)
    if (c.returns.size() != b.candidates[0].returns.size()) return false;
  return b.candidates[0].returns.size() >= 2;
}

std::optional<CandidateAnova> candidate_anova(const Bank& b) {
  if (b.n() < 2) return std::nullopt;
  CandidateAnova a;
  a.paired = paired_returns(b);
  const Squares q = squares(b, a.paired);
  a.df1 = b.n() - 1;
  a.df2 = a.paired ? (b.n() - 1) * (static_cast<int>(b.candidates[0].returns.size()) - 1)
                   : static_cast<int>(q.total_returns) - b.n();
  if (a.df2 < 1 || !(q.residual > 1e-12 * (q.residual + q.candidates + q.episodes))) return std::nullopt;
  a.f = (q.candidates / a.df1) / (q.residual / a.df2);
  a.p = f_upper_tail(a.f, a.df1, a.df2);
  a.reliability = 1.0 - 1.0 / a.f;
  return a;
}

double f_upper_quantile(double q, double d1, double d2) {
  require(q > 0 && q < 1, "F quantile", "a tail probability in (0, 1)", std::to_string(q));
  require(d1 > 0 && d2 > 0, "F quantile", "degrees of freedom > 0",
          std::to_string(d1) + ", " + std::to_string(d2));
  double lo = 0, hi = 1;
  while (f_upper_tail(hi, d1, d2) > q) hi *= 2;  // the tail falls from 1 at 0 toward 0
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (f_upper_tail(mid, d1, d2) > q ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

std::optional<GroupIcc> ensemble_icc(const Bank& b, int size) {
  const int n = b.n();
  if (size < 2 || n % size != 0 || n / size < 2) return std::nullopt;
  GroupIcc r;
  r.size = size;
  r.groups = n / size;
  std::vector<double> J(n), means(r.groups, 0.0);
  double grand = 0;
  for (int i = 0; i < n; ++i) {
    J[i] = b.candidates[i].true_value();
    means[i / size] += J[i] / size;
    grand += J[i] / n;
  }
  double ssb = 0, ssw = 0;
  for (int k = 0; k < r.groups; ++k) ssb += size * (means[k] - grand) * (means[k] - grand);
  for (int i = 0; i < n; ++i) ssw += (J[i] - means[i / size]) * (J[i] - means[i / size]);
  const double df1 = r.groups - 1, df2 = n - r.groups;
  if (!(ssw > 1e-12 * (ssw + ssb))) return std::nullopt;
  const double msb = ssb / df1, msw = ssw / df2, m = size;
  r.f = msb / msw;
  r.icc = (msb - msw) / (msb + (m - 1) * msw);
  r.p = f_upper_tail(r.f, df1, df2);
  const double fl = r.f / f_upper_quantile(0.025, df1, df2), fu = r.f * f_upper_quantile(0.025, df2, df1);
  r.lo = (fl - 1) / (fl + m - 1);
  r.hi = (fu - 1) / (fu + m - 1);
  return r;
}

}  // namespace boms::bank
