// SPDX-License-Identifier: LGPL-2.1-or-later
// The assignment solver against exhaustive search on random problems.
#include "locomotion/tracker_assignment.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

using namespace locomotion;

namespace
{

// Total cost of an assignment: chosen entries plus unassigned per row left out.
double total(const std::vector<double> &cost, int cols, double unassigned,
             const std::vector<int> &row_to_col)
{
  double s = 0;
  for (size_t i = 0; i < row_to_col.size(); ++i)
    s += row_to_col[i] < 0 ? unassigned : cost[i * cols + row_to_col[i]];
  return s;
}

// The best total by trying every assignment (each row: a free column within the gate, or none).
double brute_force(const std::vector<double> &cost, int rows, int cols, double unassigned, int row,
                   std::vector<char> &taken)
{
  if (row == rows)
    return 0;
  double best = unassigned + brute_force(cost, rows, cols, unassigned, row + 1, taken);
  for (int j = 0; j < cols; ++j) {
    const double c = cost[static_cast<size_t>(row) * cols + j];
    if (taken[j] || !(c <= unassigned))
      continue;
    taken[j] = 1;
    best = std::min(best, c + brute_force(cost, rows, cols, unassigned, row + 1, taken));
    taken[j] = 0;
  }
  return best;
}

} // namespace

TEST(AssignmentSolver, MatchesExhaustiveSearch)
{
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(0, 10);
  AssignmentSolver solver;
  std::vector<int> match;
  for (int trial = 0; trial < 300; ++trial) {
    const int rows = 1 + trial % 6, cols = 1 + (trial / 6) % 6;
    std::vector<double> cost(static_cast<size_t>(rows) * cols);
    for (double &c : cost)
      c = u(rng) < 1 ? std::numeric_limits<double>::infinity() : u(rng);
    const double unassigned = 6.0;
    solver.solve(cost, rows, cols, unassigned, match);
    ASSERT_EQ(match.size(), static_cast<size_t>(rows));
    std::vector<char> seen(cols, 0);
    for (int i = 0; i < rows; ++i) {
      if (match[i] < 0)
        continue;
      ASSERT_LT(match[i], cols);
      EXPECT_FALSE(seen[match[i]]) << "column used twice";
      seen[match[i]] = 1;
      EXPECT_LE(cost[static_cast<size_t>(i) * cols + match[i]], unassigned) << "gated pair used";
    }
    std::vector<char> taken(cols, 0);
    EXPECT_NEAR(total(cost, cols, unassigned, match),
                brute_force(cost, rows, cols, unassigned, 0, taken), 1e-9)
        << rows << "x" << cols << " trial " << trial;
  }
}

TEST(AssignmentSolver, GlobalNotGreedy)
{
  // Greedy would give row 0 its cheapest column 0 and leave row 1 with 9; the optimum swaps.
  const std::vector<double> cost{1, 2, //
                                 2, 9};
  AssignmentSolver solver;
  std::vector<int> match;
  solver.solve(cost, 2, 2, 20, match);
  EXPECT_EQ(match, (std::vector<int>{1, 0}));
}

TEST(AssignmentSolver, EverythingGatedLeavesAllUnassigned)
{
  AssignmentSolver solver;
  std::vector<int> match;
  solver.solve({50, 60, 70}, 3, 1, 10, match);
  EXPECT_EQ(match, (std::vector<int>{-1, -1, -1}));
  solver.solve({}, 0, 4, 10, match);
  EXPECT_TRUE(match.empty());
  solver.solve({}, 2, 0, 10, match);
  EXPECT_EQ(match, (std::vector<int>{-1, -1}));
}

TEST(AssignmentSolver, RejectsBadInput)
{
  AssignmentSolver solver;
  std::vector<int> match;
  EXPECT_THROW(solver.solve({1, 2, 3}, 2, 2, 10, match), std::invalid_argument);
  EXPECT_THROW(solver.solve({1}, 1, 1, 0, match), std::invalid_argument);
  EXPECT_THROW(solver.solve({1}, 1, 1, std::nan(""), match), std::invalid_argument);
}
