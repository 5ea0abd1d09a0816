// SPDX-License-Identifier: MIT
/// @file LAPJV against brute force (small), a Hungarian implementation (large), the reference's
/// extended-cost semantics, and the sparse per-component solver; rectangular, empty,
/// all-infeasible and tied cases.
#include <algorithm>
#include <limits>
#include <numeric>
#include <random>

#include "geotrack/core/lapjv.hpp"
#include "test_support.hpp"

using namespace geotrack;
using tracking::Assignment;

namespace {

/// Minimum over all assignments of min(R, C) pairs (brute force over permutations).
double brute_rectangular(const std::vector<double>& c, int rows, int cols) {
  const bool tr = rows > cols;
  const int r = tr ? cols : rows, n = tr ? rows : cols;
  const auto at = [&](int i, int j) {
    return tr ? c[static_cast<std::size_t>(j * cols + i)] : c[static_cast<std::size_t>(i * cols + j)];
  };
  std::vector<int> p(static_cast<std::size_t>(n));
  std::iota(p.begin(), p.end(), 0);
  double best = std::numeric_limits<double>::infinity();
  do {
    double s = 0;
    for (int i = 0; i < r; ++i) s += at(i, p[static_cast<std::size_t>(i)]);
    best = std::min(best, s);
  } while (std::next_permutation(p.begin(), p.end()));
  return best;
}

/// Best total of a partial matching using only pairs of cost < limit, scored as the reference's
/// extended problem: sum(c) + (R + C - 2m) * limit / 2 (brute force over subsets of rows).
double brute_extended(const std::vector<double>& c, int rows, int cols, double limit) {
  double best = std::numeric_limits<double>::infinity();
  std::vector<int> used(static_cast<std::size_t>(cols), 0);
  std::function<void(int, double, int)> rec = [&](int i, double s, int m) {
    if (i == rows) {
      best = std::min(best, s + (rows + cols - 2 * m) * limit / 2);
      return;
    }
    rec(i + 1, s, m);
    for (int j = 0; j < cols; ++j) {
      const double v = c[static_cast<std::size_t>(i * cols + j)];
      if (used[static_cast<std::size_t>(j)] || !(v < limit)) continue;
      used[static_cast<std::size_t>(j)] = 1;
      rec(i + 1, s + v, m + 1);
      used[static_cast<std::size_t>(j)] = 0;
    }
  };
  rec(0, 0.0, 0);
  return best;
}

double extended_value(const Assignment& a, int rows, int cols, double limit) {
  int m = 0;
  for (const int j : a.row_to_col) m += j >= 0;
  return a.cost + (rows + cols - 2 * m) * limit / 2;
}

/// The Hungarian method with potentials (Kuhn-Munkres, O(n^2 m)), rows <= cols.
double hungarian(const std::vector<double>& a, int n, int m, std::vector<int>& row_to_col) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(static_cast<std::size_t>(n + 1)), v(static_cast<std::size_t>(m + 1));
  std::vector<int> p(static_cast<std::size_t>(m + 1)), way(static_cast<std::size_t>(m + 1));
  for (int i = 1; i <= n; ++i) {
    p[0] = i;
    int j0 = 0;
    std::vector<double> minv(static_cast<std::size_t>(m + 1), inf);
    std::vector<char> used(static_cast<std::size_t>(m + 1), 0);
    do {
      used[static_cast<std::size_t>(j0)] = 1;
      const int i0 = p[static_cast<std::size_t>(j0)];
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= m; ++j)
        if (!used[static_cast<std::size_t>(j)]) {
          const double cur = a[static_cast<std::size_t>((i0 - 1) * m + (j - 1))] - u[static_cast<std::size_t>(i0)] -
                             v[static_cast<std::size_t>(j)];
          if (cur < minv[static_cast<std::size_t>(j)])
            minv[static_cast<std::size_t>(j)] = cur, way[static_cast<std::size_t>(j)] = j0;
          if (minv[static_cast<std::size_t>(j)] < delta) delta = minv[static_cast<std::size_t>(j)], j1 = j;
        }
      for (int j = 0; j <= m; ++j)
        if (used[static_cast<std::size_t>(j)])
          u[static_cast<std::size_t>(p[static_cast<std::size_t>(j)])] += delta, v[static_cast<std::size_t>(j)] -= delta;
        else
          minv[static_cast<std::size_t>(j)] -= delta;
      j0 = j1;
    } while (p[static_cast<std::size_t>(j0)] != 0);
    do {
      const int j1 = way[static_cast<std::size_t>(j0)];
      p[static_cast<std::size_t>(j0)] = p[static_cast<std::size_t>(j1)];
      j0 = j1;
    } while (j0);
  }
  row_to_col.assign(static_cast<std::size_t>(n), -1);
  double total = 0;
  for (int j = 1; j <= m; ++j)
    if (p[static_cast<std::size_t>(j)]) {
      row_to_col[static_cast<std::size_t>(p[static_cast<std::size_t>(j)] - 1)] = j - 1;
      total += a[static_cast<std::size_t>((p[static_cast<std::size_t>(j)] - 1) * m + (j - 1))];
    }
  return total;
}

void check_consistent(const Assignment& a, int rows, int cols) {
  REQUIRE(a.row_to_col.size() == static_cast<std::size_t>(rows));
  REQUIRE(a.col_to_row.size() == static_cast<std::size_t>(cols));
  for (int i = 0; i < rows; ++i) {
    const int j = a.row_to_col[static_cast<std::size_t>(i)];
    if (j >= 0) CHECK(a.col_to_row[static_cast<std::size_t>(j)] == i);
  }
}

std::vector<double> random_costs(std::mt19937_64& g, int rows, int cols, bool integer) {
  std::vector<double> c(static_cast<std::size_t>(rows * cols));
  std::uniform_real_distribution<double> u(0, 1);
  std::uniform_int_distribution<int> k(0, 4);
  for (double& x : c) x = integer ? k(g) / 4.0 : u(g);
  return c;
}

}  // namespace

TEST_CASE("lapjv: square and rectangular minimum equals brute force") {
  const std::uint64_t seed = 12345;
  INFO("seed " << seed);
  std::mt19937_64 g(seed);
  for (int trial = 0; trial < 300; ++trial) {
    std::uniform_int_distribution<int> d(1, 6);
    const int rows = d(g), cols = d(g);
    const bool ties = trial % 3 == 0;  // costs on a 0.25 grid: many optimal solutions
    const auto c = random_costs(g, rows, cols, ties);
    const Assignment a = tracking::solve_rectangular(c, rows, cols);
    check_consistent(a, rows, cols);
    int m = 0;
    for (const int j : a.row_to_col) m += j >= 0;
    CHECK(m == std::min(rows, cols));
    CHECK(a.cost == doctest::Approx(brute_rectangular(c, rows, cols)).epsilon(1e-12));
  }
}

TEST_CASE("lapjv: extended-cost semantics equal brute force and the sparse solver") {
  std::mt19937_64 g(777);
  tracking::SparseAssigner sparse;
  tracking::MatchResult mr;
  for (int trial = 0; trial < 300; ++trial) {
    std::uniform_int_distribution<int> d(0, 6);
    const int rows = d(g), cols = d(g);
    const double limit = trial % 2 ? 0.8 : 0.5;
    auto c = random_costs(g, rows, cols, trial % 3 == 0);
    INFO("trial " << trial << " rows " << rows << " cols " << cols);
    const Assignment a = tracking::lapjv_extended<double>(c, rows, cols, limit);
    check_consistent(a, rows, cols);
    for (int i = 0; i < rows; ++i) {
      const int j = a.row_to_col[static_cast<std::size_t>(i)];
      if (j >= 0) CHECK(c[static_cast<std::size_t>(i * cols + j)] < limit);  // never at or over the limit
    }
    const double want = brute_extended(c, rows, cols, limit);
    CHECK(extended_value(a, rows, cols, limit) == doctest::Approx(want).epsilon(1e-12));
    std::vector<tracking::Edge> edges;
    for (int i = 0; i < rows; ++i)
      for (int j = 0; j < cols; ++j) edges.push_back({i, j, c[static_cast<std::size_t>(i * cols + j)]});
    sparse.solve(rows, cols, edges, limit, mr);
    double s = 0;
    for (const auto& [i, j] : mr.matches) s += c[static_cast<std::size_t>(i * cols + j)];
    const int m = static_cast<int>(mr.matches.size());
    CHECK(s + (rows + cols - 2 * m) * limit / 2 == doctest::Approx(want).epsilon(1e-12));
    CHECK(mr.unmatched_rows.size() == static_cast<std::size_t>(rows - m));
    CHECK(mr.unmatched_cols.size() == static_cast<std::size_t>(cols - m));
    CHECK(std::is_sorted(mr.matches.begin(), mr.matches.end()));
  }
}

TEST_CASE("lapjv: post-filtering a plain optimum is not the reference semantics") {
  // The plain optimum is (0,1) + (1,0) = 0.7 + 0.75 (the alternative uses 5.0); both pass a
  // <= 0.8 filter. The extended problem prefers (0,0) alone: 0.1 + 2 * 0.4 = 0.9 < 1.45.
  const std::vector<double> c = {0.1, 0.7, 0.75, 5.0};
  const Assignment plain = tracking::solve_rectangular(c, 2, 2);
  CHECK(plain.row_to_col[0] == 1);
  CHECK(plain.row_to_col[1] == 0);
  const Assignment ext = tracking::lapjv_extended<double>(c, 2, 2, 0.8);
  CHECK(ext.row_to_col[0] == 0);
  CHECK(ext.row_to_col[1] == -1);
}

TEST_CASE("lapjv: large random problems equal the Hungarian method") {
  std::mt19937_64 g(4242);
  for (const auto& [rows, cols] : std::vector<std::pair<int, int>>{{50, 50}, {120, 80}, {80, 200}, {300, 300}}) {
    const auto c = random_costs(g, rows, cols, false);
    const Assignment a = tracking::solve_rectangular(c, rows, cols);
    check_consistent(a, rows, cols);
    std::vector<int> r2c;
    double h = 0;
    if (rows <= cols) {
      h = hungarian(c, rows, cols, r2c);
    } else {
      std::vector<double> t(c.size());
      for (int i = 0; i < rows; ++i)
        for (int j = 0; j < cols; ++j)
          t[static_cast<std::size_t>(j * rows + i)] = c[static_cast<std::size_t>(i * cols + j)];
      h = hungarian(t, cols, rows, r2c);
    }
    CHECK(a.cost == doctest::Approx(h).epsilon(1e-10));
  }
  // Integer costs with many ties: the optimum value is unique even if the assignment is not.
  const auto c = random_costs(g, 100, 100, true);
  std::vector<int> r2c;
  CHECK(tracking::solve_rectangular(c, 100, 100).cost == doctest::Approx(hungarian(c, 100, 100, r2c)));
}

TEST_CASE("lapjv: empty and all-infeasible problems") {
  const std::vector<double> none;
  const Assignment e = tracking::lapjv_extended<double>(none, 0, 5, 0.8);
  CHECK(e.row_to_col.empty());
  CHECK(std::all_of(e.col_to_row.begin(), e.col_to_row.end(), [](int r) { return r == -1; }));
  CHECK(tracking::solve_rectangular(none, 3, 0).row_to_col == std::vector<int>{-1, -1, -1});
  const std::vector<double> high = {0.9, 1.0, 0.8, 2.0, 0.95, 0.81};  // all >= 0.8 (0.8 itself: a tie, not chosen)
  const Assignment a = tracking::lapjv_extended<double>(high, 2, 3, 0.8);
  CHECK(a.row_to_col == std::vector<int>{-1, -1});
  tracking::SparseAssigner s;
  tracking::MatchResult mr;
  std::vector<tracking::Edge> edges = {{0, 0, 0.9}, {1, 2, 0.8}, {0, 1, std::numeric_limits<double>::quiet_NaN()}};
  s.solve(2, 3, edges, 0.8, mr);
  CHECK(mr.matches.empty());
  CHECK(mr.unmatched_rows == std::vector<int>{0, 1});
  CHECK(mr.unmatched_cols == std::vector<int>{0, 1, 2});
  s.solve(0, 0, {}, 0.8, mr);
  CHECK(mr.matches.empty());
}

TEST_CASE("lapjv: tied costs give an optimal and consistent assignment") {
  const std::vector<double> c(16, 0.3);
  const Assignment a = tracking::lapjv_extended<double>(c, 4, 4, 0.8);
  check_consistent(a, 4, 4);
  CHECK(std::count_if(a.row_to_col.begin(), a.row_to_col.end(), [](int j) { return j >= 0; }) == 4);
  CHECK(a.cost == doctest::Approx(1.2));
}
