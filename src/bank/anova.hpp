// Do a bank's candidates differ beyond episode noise? A one-way analysis of
// variance of the stored returns by candidate, and the F distribution's tail
// it needs (no statistics library: the regularized incomplete beta function
// by its continued fraction).
#pragma once

#include <optional>

#include "bank/bank.hpp"

namespace boms::bank {

// I_x(a, b), the regularized incomplete beta function, for a, b > 0 and x in [0, 1].
double incomplete_beta(double a, double b, double x);
// P(X > f) for X ~ F(d1, d2): I_{d2 / (d2 + d1 f)}(d2 / 2, d1 / 2); 1 for f <= 0.
double f_upper_tail(double f, double d1, double d2);

// The stored returns grouped by candidate: F = between-candidate mean square
// over within-candidate mean square (df n - 1 and N - n for N returns), its
// p-value P(F(df1, df2) > F), and the reliability of the candidates' true
// values, 1 - 1/F (ICC(1, k): the share of their variance that is not episode
// noise; at or below 0 when they differ no more than noise alone makes them).
// A bank built with shared evaluation seeds (built_with.evaluation_seeds =
// "shared", every candidate with the same number of returns) pairs episode k
// of every candidate, so its test is the two-way one without replication:
// the episodes' effect (their common start state and noise) is taken out of
// the residual, df (n - 1) and (n - 1)(m - 1) for m returns each.
struct CandidateAnova {
  double f = 0, p = 1, reliability = 0;
  int df1 = 0, df2 = 0;
  bool paired = false;
};
// Whether a bank's returns are paired: built with shared evaluation seeds
// (built_with.evaluation_seeds = "shared"), every candidate with the same
// number (two or more) of returns, episode k of each from the same seed.
bool paired_returns(const Bank& b);

// Undefined (nullopt) with fewer than two candidates, without a candidate of
// two or more returns, or when no candidate's returns vary.
std::optional<CandidateAnova> candidate_anova(const Bank& b);

// The F distribution's upper quantile: f with P(F(d1, d2) > f) = q, for q in
// (0, 1) (bisection on f_upper_tail, to a relative 1e-12).
double f_upper_quantile(double q, double d1, double d2);

// Does the true value follow the ensemble? ICC(1) of the candidates' true
// values (the means of their stored returns) in contiguous groups of `size`
// (a bank lists its candidates ensemble seed by seed, `size` = the profile's
// keep_last): (MSB - MSW) / (MSB + (size - 1) MSW) from the one-way analysis
// of variance of the true values by group, its 95% interval from the F
// distribution (Shrout and Fleiss, 1979: F / F_0.975(g - 1, N - g) and
// F x F_0.975(N - g, g - 1) mapped through (F - 1) / (F + size - 1)), and
// the F test's one-sided p-value P(F(g - 1, N - g) > F). Undefined (nullopt)
// unless size >= 2 divides the N candidates into g >= 2 groups and the true
// values vary within a group.
struct GroupIcc {
  double icc = 0, lo = 0, hi = 0, f = 0, p = 1;
  int groups = 0, size = 0;
};
std::optional<GroupIcc> ensemble_icc(const Bank& b, int size);

}  // namespace boms::bank
