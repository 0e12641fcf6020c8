// User-supplied distances between candidates, for `boms select init --distances`.
//
// Plain text, '#' starts a comment, numbers separated by commas and/or blanks.
// Either a full N x N matrix (N lines of N numbers):
//     0, 1.5, 2.0
//     1.4, 0, 0.7
//     2.1, 0.8, 0
// or per-candidate rows d(M_i, .), one line each, prefixed by "i:" (rows of
// candidates never listed must come with their evaluation, `tell --row`):
//     4: 0.3 1.2 0 2.2
// Entries must be finite and >= 0, and d(M_i, M_i) = 0 (to 1e-9 relative).
#pragma once

#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>
#include <string_view>

namespace boms::session {

struct DistanceInput {
  int n = 0;
  std::optional<Eigen::MatrixXd> full;  // the matrix form
  std::map<int, Eigen::VectorXd> rows;  // the row form
};

// expected_n < 0: inferred from the file. Errors name source:line.
DistanceInput parse_distances(std::string_view text, const std::string& source, int expected_n = -1);
DistanceInput read_distances(const std::string& path, int expected_n = -1);
// The matrix form of a distance file, every digit kept (%.17g: parses back to
// the same doubles), with a comment line naming `writer`.
std::string format_matrix(const Eigen::MatrixXd& d, const std::string& writer);
// Checks one row (length n, finite, >= 0, zero at its own index).
void check_row(const Eigen::VectorXd& row, int candidate, int n, const std::string& where);

}  // namespace boms::session
