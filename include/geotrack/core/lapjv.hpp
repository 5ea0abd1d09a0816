// SPDX-License-Identifier: MIT
/// @file Exact linear assignment: a Jonker-Volgenant shortest-augmenting-path solver (dense,
/// square), the rectangular min-cost assignment built on it, the reference's extended-cost /
/// cost-limit semantics (`lapjv(cost, extend_cost=True, cost_limit=thresh)`, as
/// Ultralytics calls lap), and the same semantics on a sparse edge list solved per connected
/// component (what the trackers use: IoU costs are sparse).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <span>
#include <utility>
#include <vector>

#include "geotrack/core/error.hpp"

namespace geotrack {

/// Buffers of the solvers, reused between calls so that a warm solver does not allocate.
struct LapWorkspace {
  std::vector<double> v, d, dense;
  std::vector<int> pred, x, y, free_rows, ready;
  std::vector<unsigned char> done;
};

/// Solves the square assignment problem min sum_i cost(i, x_i) exactly (Jonker & Volgenant 1987:
/// column reduction, then one shortest augmenting path per free row with column duals).
/// @param cost n x n, row-major, finite. @param x row -> column, @param y column -> row (size n).
/// @returns the optimal total cost. Ties: the first column (lowest index) of minimum reduced cost,
/// an unassigned one preferred. Complexity O(n^3) worst case; allocation-free with a warm `ws`.
inline double lapjv_square(std::span<const double> cost, int n, std::span<int> x, std::span<int> y, LapWorkspace& ws) {
  GEOTRACK_ASSERT(n >= 0 && cost.size() >= static_cast<std::size_t>(n) * static_cast<std::size_t>(n),
                  "cost must hold n*n entries");
  GEOTRACK_ASSERT(x.size() >= static_cast<std::size_t>(n) && y.size() >= static_cast<std::size_t>(n),
                  "x and y must hold n entries");
  if (n == 0) return 0.0;
  const auto N = static_cast<std::size_t>(n);
  const auto c = [&](int i, int j) { return cost[static_cast<std::size_t>(i) * N + static_cast<std::size_t>(j)]; };
  ws.v.assign(N, 0.0), ws.d.resize(N), ws.pred.resize(N), ws.done.resize(N);
  std::fill(x.begin(), x.begin() + n, -1);
  std::fill(y.begin(), y.begin() + n, -1);
  auto& v = ws.v;
  // Column reduction (columns in reverse order, as JV): v_j = min_i c_ij; assign if row free.
  for (int j = n - 1; j >= 0; --j) {
    int imin = 0;
    double mn = c(0, j);
    for (int i = 1; i < n; ++i)
      if (c(i, j) < mn) mn = c(i, j), imin = i;
    v[static_cast<std::size_t>(j)] = mn;
    if (x[static_cast<std::size_t>(imin)] < 0)
      x[static_cast<std::size_t>(imin)] = j, y[static_cast<std::size_t>(j)] = imin;
  }
  ws.free_rows.clear();
  for (int i = 0; i < n; ++i)
    if (x[static_cast<std::size_t>(i)] < 0) ws.free_rows.push_back(i);
  // Augmentation: Dijkstra over reduced costs c_ij - v_j from each free row.
  for (const int f : ws.free_rows) {
    for (int j = 0; j < n; ++j) {
      const auto J = static_cast<std::size_t>(j);
      ws.d[J] = c(f, j) - v[J], ws.pred[J] = f, ws.done[J] = 0;
    }
    ws.ready.clear();
    int jend = -1;
    double mu = 0;
    while (true) {
      int jmin = -1;
      double dmin = std::numeric_limits<double>::infinity();
      for (int j = 0; j < n; ++j) {
        const auto J = static_cast<std::size_t>(j);
        if (ws.done[J]) continue;
        if (ws.d[J] < dmin || (ws.d[J] == dmin && jmin >= 0 && y[J] < 0 && y[static_cast<std::size_t>(jmin)] >= 0) ||
            jmin < 0)
          dmin = ws.d[J], jmin = j;
      }
      const auto Jm = static_cast<std::size_t>(jmin);
      ws.done[Jm] = 1, ws.ready.push_back(jmin), mu = dmin;
      if (y[Jm] < 0) {
        jend = jmin;
        break;
      }
      const int i = y[Jm];
      const double ui = c(i, jmin) - v[Jm];
      for (int k = 0; k < n; ++k) {
        const auto K = static_cast<std::size_t>(k);
        if (ws.done[K]) continue;
        const double nd = mu + (c(i, k) - v[K] - ui);
        if (nd < ws.d[K]) ws.d[K] = nd, ws.pred[K] = i;
      }
    }
    for (const int k : ws.ready) v[static_cast<std::size_t>(k)] += ws.d[static_cast<std::size_t>(k)] - mu;
    for (int j = jend;;) {
      const int i = ws.pred[static_cast<std::size_t>(j)];
      y[static_cast<std::size_t>(j)] = i;
      const int prev = x[static_cast<std::size_t>(i)];
      x[static_cast<std::size_t>(i)] = j;
      if (i == f) break;
      j = prev;
    }
  }
  double total = 0;
  for (int i = 0; i < n; ++i) total += c(i, x[static_cast<std::size_t>(i)]);
  return total;
}

/// An assignment of rows to columns; -1 = unassigned.
struct [[nodiscard]] Assignment {
  std::vector<int> row_to_col;
  std::vector<int> col_to_row;
  double cost = 0;  ///< sum of the costs of the assigned pairs
};

/// Rectangular minimum-cost assignment (scipy `linear_sum_assignment` semantics): assigns
/// min(rows, cols) pairs of minimum total cost. @param cost rows x cols, row-major, finite.
inline Assignment solve_rectangular(std::span<const double> cost, int rows, int cols) {
  GEOTRACK_ASSERT(
      rows >= 0 && cols >= 0 && cost.size() >= static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols),
      "cost must hold rows*cols entries");
  Assignment out{std::vector<int>(static_cast<std::size_t>(rows), -1),
                 std::vector<int>(static_cast<std::size_t>(cols), -1), 0.0};
  const int n = std::max(rows, cols);
  if (rows == 0 || cols == 0) return out;
  LapWorkspace ws;
  std::vector<double> sq(static_cast<std::size_t>(n) * static_cast<std::size_t>(n), 0.0);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j)
      sq[static_cast<std::size_t>(i) * static_cast<std::size_t>(n) + static_cast<std::size_t>(j)] =
          cost[static_cast<std::size_t>(i) * static_cast<std::size_t>(cols) + static_cast<std::size_t>(j)];
  std::vector<int> x(static_cast<std::size_t>(n)), y(static_cast<std::size_t>(n));
  (void)lapjv_square(sq, n, x, y, ws);
  for (int i = 0; i < rows; ++i) {
    const int j = x[static_cast<std::size_t>(i)];
    if (j < cols) {
      out.row_to_col[static_cast<std::size_t>(i)] = j, out.col_to_row[static_cast<std::size_t>(j)] = i;
      out.cost += cost[static_cast<std::size_t>(i) * static_cast<std::size_t>(cols) + static_cast<std::size_t>(j)];
    }
  }
  return out;
}

/// The reference's thresholded assignment: the R x C matrix embedded in an (R+C) x (R+C) one whose
/// off-block entries are cost_limit / 2 and whose bottom-right block is 0, solved exactly; a pair
/// is kept only when it lands in the real block. Entries >= cost_limit or NaN are made strictly
/// worse than leaving both unassigned, so a pair is chosen only if its cost is < cost_limit.
/// Dense, O((R+C)^3): the reference check; trackers use `SparseAssigner`.
template <class T>
inline Assignment lapjv_extended(std::span<const T> cost, int rows, int cols, double cost_limit) {
  GEOTRACK_ASSERT(std::isfinite(cost_limit), "cost_limit must be finite");
  Assignment out{std::vector<int>(static_cast<std::size_t>(rows), -1),
                 std::vector<int>(static_cast<std::size_t>(cols), -1), 0.0};
  if (rows == 0 || cols == 0) return out;
  const int n = rows + cols;
  const auto N = static_cast<std::size_t>(n);
  const double bad = cost_limit + std::max(1.0, std::abs(cost_limit));
  std::vector<double> ext(N * N, cost_limit / 2);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      double& e = ext[static_cast<std::size_t>(i) * N + static_cast<std::size_t>(j)];
      if (i >= rows && j >= cols) e = 0;
      if (i < rows && j < cols) {
        const double cij = static_cast<double>(
            cost[static_cast<std::size_t>(i) * static_cast<std::size_t>(cols) + static_cast<std::size_t>(j)]);
        e = (cij < cost_limit) ? cij : bad;
      }
    }
  LapWorkspace ws;
  std::vector<int> x(N), y(N);
  (void)lapjv_square(ext, n, x, y, ws);
  for (int i = 0; i < rows; ++i) {
    const int j = x[static_cast<std::size_t>(i)];
    if (j < cols) {
      out.row_to_col[static_cast<std::size_t>(i)] = j, out.col_to_row[static_cast<std::size_t>(j)] = i;
      out.cost += static_cast<double>(
          cost[static_cast<std::size_t>(i) * static_cast<std::size_t>(cols) + static_cast<std::size_t>(j)]);
    }
  }
  return out;
}

/// A feasible pair of a sparse assignment problem.
struct Edge {
  int row = 0;
  int col = 0;
  double cost = 0;
};

/// Result of a thresholded assignment, in the reference's order: matches by ascending row,
/// unmatched rows and columns ascending.
struct MatchResult {
  std::vector<std::pair<int, int>> matches;
  std::vector<int> unmatched_rows;
  std::vector<int> unmatched_cols;
  void clear() { matches.clear(), unmatched_rows.clear(), unmatched_cols.clear(); }
};

/// The connected components of a bipartite graph given as edges (`.row` in 0..rows-1, `.col` in
/// 0..cols-1): union-find with path halving, the smaller node the root (so a component's root is
/// its smallest node whatever the edge order). Shared by the sparse assigners (`SparseAssigner`,
/// tracking's maximum-gain assigner). Buffers reused between calls; not thread-safe.
class EdgeComponents {
 public:
  /// Groups the edge indices by component, in ascending order inside each component.
  template <class E>
  void group(int rows, int cols, std::span<const E> edges) {
    parent_.resize(static_cast<std::size_t>(rows) + static_cast<std::size_t>(cols));
    std::iota(parent_.begin(), parent_.end(), 0);
    for (const E& e : edges) unite(e.row, rows + e.col);
    order_.resize(edges.size());
    std::iota(order_.begin(), order_.end(), 0);
    root_.resize(edges.size());
    for (std::size_t k = 0; k < edges.size(); ++k) root_[k] = find(edges[k].row);
    std::sort(order_.begin(), order_.end(), [&](int a, int b) {
      const auto A = static_cast<std::size_t>(a), B = static_cast<std::size_t>(b);
      return root_[A] != root_[B] ? root_[A] < root_[B] : a < b;
    });
  }
  /// The index of the k-th edge in component order.
  [[nodiscard]] std::size_t edge(std::size_t k) const noexcept { return static_cast<std::size_t>(order_[k]); }
  /// Calls f(s, e) for each component, whose edges are edge(s) .. edge(e - 1), components by root.
  template <class F>
  void for_each(F&& f) const {
    for (std::size_t s = 0; s < order_.size();) {
      std::size_t e = s;
      while (e < order_.size() && root_[edge(e)] == root_[edge(s)]) ++e;
      f(s, e);
      s = e;
    }
  }

 private:
  int find(int a) {
    while (parent_[static_cast<std::size_t>(a)] != a) {
      parent_[static_cast<std::size_t>(a)] = parent_[static_cast<std::size_t>(parent_[static_cast<std::size_t>(a)])];
      a = parent_[static_cast<std::size_t>(a)];
    }
    return a;
  }
  void unite(int a, int b) {
    a = find(a), b = find(b);
    if (a != b) parent_[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
  }

  std::vector<int> parent_, order_, root_;
};

/// The extended-cost / cost-limit assignment on a sparse edge list: edges of cost >= cost_limit
/// (or NaN) are dropped, the bipartite graph of the rest is split into connected components and
/// each component is solved exactly as its own extended problem (the optimum of the whole
/// problem is the sum of the components' optima). Allocation-free once warm. Not thread-safe
/// (one assigner per thread).
class SparseAssigner {
 public:
  /// @param rows, cols problem size; @param edges pairs (any order, no duplicates).
  void solve(int rows, int cols, std::span<const Edge> edges, double cost_limit, MatchResult& out) {
    GEOTRACK_ASSERT(std::isfinite(cost_limit), "cost_limit must be finite");
    out.clear();
    const auto R = static_cast<std::size_t>(rows), C = static_cast<std::size_t>(cols);
    row_match_.assign(R, -1), col_match_.assign(C, -1);
    kept_.clear();
    for (const Edge& e : edges) {
      if (!(e.cost < cost_limit)) continue;
      GEOTRACK_ASSERT(e.row >= 0 && e.row < rows && e.col >= 0 && e.col < cols, "edge out of range");
      kept_.push_back(e);
    }
    components_.group(rows, cols, std::span<const Edge>(kept_));
    local_row_.assign(R, -1), local_col_.assign(C, -1);
    components_.for_each([&](std::size_t s, std::size_t e) { solve_component(s, e, cost_limit); });
    for (int i = 0; i < rows; ++i) {
      const int j = row_match_[static_cast<std::size_t>(i)];
      if (j >= 0)
        out.matches.emplace_back(i, j);
      else
        out.unmatched_rows.push_back(i);
    }
    for (int j = 0; j < cols; ++j)
      if (col_match_[static_cast<std::size_t>(j)] < 0) out.unmatched_cols.push_back(j);
  }

 private:
  void solve_component(std::size_t s, std::size_t e, double limit) {
    rows_.clear(), cols_.clear();
    for (std::size_t k = s; k < e; ++k) {
      const Edge& ed = kept_[components_.edge(k)];
      if (local_row_[static_cast<std::size_t>(ed.row)] < 0) {
        local_row_[static_cast<std::size_t>(ed.row)] = static_cast<int>(rows_.size());
        rows_.push_back(ed.row);
      }
      if (local_col_[static_cast<std::size_t>(ed.col)] < 0) {
        local_col_[static_cast<std::size_t>(ed.col)] = static_cast<int>(cols_.size());
        cols_.push_back(ed.col);
      }
    }
    if (e - s == 1) {  // a single feasible pair: match it
      const Edge& ed = kept_[components_.edge(s)];
      row_match_[static_cast<std::size_t>(ed.row)] = ed.col, col_match_[static_cast<std::size_t>(ed.col)] = ed.row;
    } else {
      // Keep the global row/column order inside the component (ties resolve by index).
      std::sort(rows_.begin(), rows_.end());
      std::sort(cols_.begin(), cols_.end());
      for (std::size_t i = 0; i < rows_.size(); ++i)
        local_row_[static_cast<std::size_t>(rows_[i])] = static_cast<int>(i);
      for (std::size_t j = 0; j < cols_.size(); ++j)
        local_col_[static_cast<std::size_t>(cols_[j])] = static_cast<int>(j);
      const std::size_t r = rows_.size(), c = cols_.size(), n = r + c;
      const double bad = limit + std::max(1.0, std::abs(limit));
      auto& m = ws_.dense;
      m.assign(n * n, limit / 2);
      for (std::size_t i = 0; i < r; ++i) std::fill_n(m.begin() + static_cast<std::ptrdiff_t>(i * n), c, bad);
      for (std::size_t i = r; i < n; ++i) std::fill_n(m.begin() + static_cast<std::ptrdiff_t>(i * n + c), r, 0.0);
      for (std::size_t k = s; k < e; ++k) {
        const Edge& ed = kept_[components_.edge(k)];
        m[static_cast<std::size_t>(local_row_[static_cast<std::size_t>(ed.row)]) * n +
          static_cast<std::size_t>(local_col_[static_cast<std::size_t>(ed.col)])] = ed.cost;
      }
      xs_.resize(n), ys_.resize(n);
      (void)lapjv_square(m, static_cast<int>(n), xs_, ys_, ws_);
      for (std::size_t i = 0; i < r; ++i) {
        const auto j = static_cast<std::size_t>(xs_[i]);
        if (j < c)
          row_match_[static_cast<std::size_t>(rows_[i])] = cols_[j],
          col_match_[static_cast<std::size_t>(cols_[j])] = rows_[i];
      }
    }
    for (const int i : rows_) local_row_[static_cast<std::size_t>(i)] = -1;
    for (const int j : cols_) local_col_[static_cast<std::size_t>(j)] = -1;
  }

  LapWorkspace ws_;
  std::vector<Edge> kept_;
  EdgeComponents components_;
  std::vector<int> local_row_, local_col_, rows_, cols_, xs_, ys_;
  std::vector<int> row_match_, col_match_;
};

/// The names under tracking::, where they lived before core/.
namespace tracking {
using geotrack::Assignment;
using geotrack::Edge;
using geotrack::EdgeComponents;
using geotrack::lapjv_extended;
using geotrack::lapjv_square;
using geotrack::LapWorkspace;
using geotrack::MatchResult;
using geotrack::solve_rectangular;
using geotrack::SparseAssigner;
}  // namespace tracking

}  // namespace geotrack
