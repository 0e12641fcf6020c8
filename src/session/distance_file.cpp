#include "session/distance_file.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <vector>

#include "core/error.hpp"

namespace boms::session {

namespace {

constexpr int kMaxCandidates = 100000;

bool is_sep(char c) { return c == ',' || c == ' ' || c == '\t' || c == '\r'; }

std::vector<double> parse_numbers(std::string_view s, const std::string& where) {
  std::vector<double> v;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && is_sep(s[i])) ++i;
    if (i >= s.size()) break;
    std::size_t j = i;
    while (j < s.size() && !is_sep(s[j])) ++j;
    std::string_view tok = s.substr(i, j - i);
    double x = 0;
    const char* b = tok.data();
    if (!tok.empty() && tok[0] == '+') ++b;
    auto [p, ec] = std::from_chars(b, tok.data() + tok.size(), x);
    if (ec != std::errc() || p != tok.data() + tok.size())
      throw InputError(where + ", entry " + std::to_string(v.size()), "a number",
                       "'" + std::string(tok) + "'");
    if (!std::isfinite(x) || x < 0)
      throw InputError(where + ", entry " + std::to_string(v.size()), "a finite distance >= 0",
                       std::string(tok));
    v.push_back(x);
    if (v.size() > static_cast<std::size_t>(kMaxCandidates))
      throw InputError(where, "at most " + std::to_string(kMaxCandidates) + " distances per line", "more");
    i = j;
  }
  return v;
}

}  // namespace

void check_row(const Eigen::VectorXd& row, int c, int n, const std::string& where) {
  if (row.size() != n)
    throw InputError(where, std::to_string(n) + " distances (one per candidate)", std::to_string(row.size()));
  if (c < 0 || c >= n)
    throw InputError(where, "a candidate index in [0, " + std::to_string(n) + ")", std::to_string(c));
  double mx = 0;
  for (int j = 0; j < n; ++j) {
    if (!std::isfinite(row[j]) || row[j] < 0)
      throw InputError(where + ", entry " + std::to_string(j), "a finite distance >= 0",
                       std::to_string(row[j]));
    mx = std::max(mx, row[j]);
  }
  if (row[c] > 1e-9 * std::max(1.0, mx))
    throw InputError(where + ", entry " + std::to_string(c),
                     "d(M_i, M_i) = 0 for candidate " + std::to_string(c), std::to_string(row[c]));
}

DistanceInput parse_distances(std::string_view text, const std::string& source, int expected_n) {
  if (text.substr(0, 3) == "\xEF\xBB\xBF")
    text.remove_prefix(3);                                 // a UTF-8 byte-order mark (spreadsheets write one)
  std::vector<std::pair<int, std::vector<double>>> lines;  // (row index or -1, numbers)
  std::vector<int> line_no;
  std::size_t pos = 0;
  int ln = 0;
  while (pos <= text.size()) {
    std::size_t nl = text.find('\n', pos);
    std::string_view line =
        text.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
    ++ln;
    pos = nl == std::string_view::npos ? text.size() + 1 : nl + 1;
    if (auto h = line.find('#'); h != std::string_view::npos) line = line.substr(0, h);
    std::size_t a = 0;
    while (a < line.size() && is_sep(line[a])) ++a;
    if (a == line.size()) continue;
    const std::string where = source + ":" + std::to_string(ln);
    int idx = -1;
    if (auto colon = line.find(':'); colon != std::string_view::npos) {
      std::string_view head = line.substr(a, colon - a);
      while (!head.empty() && is_sep(head.back())) head.remove_suffix(1);
      auto [p, ec] = std::from_chars(head.data(), head.data() + head.size(), idx);
      if (ec != std::errc() || p != head.data() + head.size() || idx < 0 || idx >= kMaxCandidates)
        throw InputError(where, "a candidate index before ':' in [0, " + std::to_string(kMaxCandidates) + ")",
                         "'" + std::string(head) + "'");
      line = line.substr(colon + 1);
    }
    if (!lines.empty() && (idx < 0) != (lines.front().first < 0))
      throw InputError(where, "one form for the whole file (a full matrix, or rows all prefixed by 'i:')",
                       "a mix of both");
    lines.push_back({idx, parse_numbers(line, where)});
    line_no.push_back(ln);
    if (lines.size() > static_cast<std::size_t>(kMaxCandidates))
      throw InputError(source, "at most " + std::to_string(kMaxCandidates) + " lines", "more");
  }
  if (lines.empty()) throw InputError(source, "a distance matrix or distance rows", "no numbers");
  DistanceInput d;
  const int width = static_cast<int>(lines.front().second.size());
  d.n = expected_n >= 0 ? expected_n : width;
  if (d.n < 1) throw InputError(source + ":" + std::to_string(line_no[0]), "at least one distance", "none");
  for (std::size_t k = 0; k < lines.size(); ++k)
    if (static_cast<int>(lines[k].second.size()) != d.n)
      throw InputError(source + ":" + std::to_string(line_no[k]),
                       std::to_string(d.n) + " distances (one per candidate" +
                           (expected_n >= 0 ? ", as many as the " + std::to_string(expected_n) +
                                                  " candidates of the session)"
                                            : ", as on the first line)"),
                       std::to_string(lines[k].second.size()));
  if (lines.front().first < 0) {
    if (static_cast<int>(lines.size()) != d.n)
      throw InputError(source, "a square matrix: " + std::to_string(d.n) + " lines of " + std::to_string(d.n),
                       std::to_string(lines.size()) + " lines");
    d.full = Eigen::MatrixXd(d.n, d.n);
    for (int i = 0; i < d.n; ++i) {
      Eigen::VectorXd r = Eigen::Map<const Eigen::VectorXd>(lines[i].second.data(), d.n);
      check_row(r, i, d.n, source + ":" + std::to_string(line_no[i]));
      d.full->row(i) = r.transpose();
    }
  } else {
    for (std::size_t k = 0; k < lines.size(); ++k) {
      const int i = lines[k].first;
      const std::string where = source + ":" + std::to_string(line_no[k]);
      if (i >= d.n)
        throw InputError(where, "a candidate index in [0, " + std::to_string(d.n) + ")", std::to_string(i));
      if (d.rows.count(i))
        throw InputError(where, "one row per candidate", "a second row for candidate " + std::to_string(i));
      Eigen::VectorXd r = Eigen::Map<const Eigen::VectorXd>(lines[k].second.data(), d.n);
      check_row(r, i, d.n, where);
      d.rows[i] = r;
    }
  }
  return d;
}

DistanceInput read_distances(const std::string& path, int expected_n) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw IoError(path, "a readable distance file", "no such file or unreadable");
  std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  return parse_distances(text, path, expected_n);
}

std::string format_matrix(const Eigen::MatrixXd& d, const std::string& writer) {
  std::string s = "# " + std::to_string(d.rows()) + " x " + std::to_string(d.cols()) +
                  " distance matrix written by " + writer + "\n";
  char buf[40];
  for (Eigen::Index i = 0; i < d.rows(); ++i) {
    for (Eigen::Index j = 0; j < d.cols(); ++j) {
      std::snprintf(buf, sizeof buf, "%s%.17g", j ? " " : "", d(i, j));
      s += buf;
    }
    s += "\n";
  }
  return s;
}

}  // namespace boms::session
