// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/tracker_assignment.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace locomotion
{

// Written by hand: OpenCV has no public assignment solver and Eigen none at all; this is the
// O(n² m) shortest-augmenting-path form of the Hungarian method (Kuhn-Munkres with potentials).
void AssignmentSolver::solve(const std::vector<double> &cost, int rows, int cols,
                             double unassigned_cost, std::vector<int> &row_to_col)
{
  if (rows < 0 || cols < 0 || cost.size() != static_cast<size_t>(rows) * cols)
    throw std::invalid_argument("assignment: cost has " + std::to_string(cost.size()) +
                                " entries, expected rows × cols = " + std::to_string(rows) + " × " +
                                std::to_string(cols));
  if (!(unassigned_cost > 0) || !std::isfinite(unassigned_cost))
    throw std::invalid_argument("assignment: unassigned_cost must be a positive finite number");
  row_to_col.assign(rows, -1);
  if (rows == 0 || cols == 0)
    return;

  // One dummy column per row at unassigned_cost lets every row stay unassigned; gated entries
  // cost more than a dummy, so an optimal solution never uses them.
  const int n = rows, m = cols + rows;
  const double gated = 2 * unassigned_cost;
  padded_.resize(static_cast<size_t>(n) * m);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      double c = unassigned_cost;
      if (j < cols) {
        c = cost[static_cast<size_t>(i) * cols + j];
        if (!std::isfinite(c) || c > unassigned_cost)
          c = gated;
      }
      padded_[static_cast<size_t>(i) * m + j] = c;
    }

  // 1-based arrays, column 0 is the virtual start of each augmenting path.
  const double inf = std::numeric_limits<double>::infinity();
  u_.assign(n + 1, 0.0);
  v_.assign(m + 1, 0.0);
  match_.assign(m + 1, 0); // row matched to each column, 0 for none
  way_.assign(m + 1, 0);
  for (int i = 1; i <= n; ++i) {
    match_[0] = i;
    int j0 = 0;
    min_slack_.assign(m + 1, inf);
    used_.assign(m + 1, 0);
    do {
      used_[j0] = 1;
      const int i0 = match_[j0];
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= m; ++j) {
        if (used_[j])
          continue;
        const double cur = padded_[static_cast<size_t>(i0 - 1) * m + (j - 1)] - u_[i0] - v_[j];
        if (cur < min_slack_[j]) {
          min_slack_[j] = cur;
          way_[j] = j0;
        }
        if (min_slack_[j] < delta) {
          delta = min_slack_[j];
          j1 = j;
        }
      }
      for (int j = 0; j <= m; ++j) {
        if (used_[j]) {
          u_[match_[j]] += delta;
          v_[j] -= delta;
        } else {
          min_slack_[j] -= delta;
        }
      }
      j0 = j1;
    } while (match_[j0] != 0);
    do { // flip the augmenting path
      const int j1 = way_[j0];
      match_[j0] = match_[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  for (int j = 1; j <= cols; ++j) {
    const int i = match_[j];
    if (i != 0 && padded_[static_cast<size_t>(i - 1) * m + (j - 1)] <= unassigned_cost)
      row_to_col[i - 1] = j - 1;
  }
}

} // namespace locomotion
