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

}  // namespace boms::bank
