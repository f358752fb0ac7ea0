// SPDX-License-Identifier: LGPL-2.1-or-later
// Minimum-cost one-to-one assignment of tracks to detections (the Hungarian method).
#pragma once

#include <vector>

namespace locomotion
{

// Solves rectangular assignment problems with a cost for leaving a row unassigned; keeps its
// buffers between calls so that a tracker's per-frame solve allocates nothing in steady state.
class AssignmentSolver
{
public:
  // cost is rows × cols, row-major; entries above unassigned_cost (or not finite) are gated out.
  // Minimises the sum of the chosen entries plus unassigned_cost per row left unassigned, and
  // writes for each row its column or -1 into row_to_col. Throws std::invalid_argument on a cost
  // vector of the wrong size or an unassigned_cost that is not a positive finite number.
  void solve(const std::vector<double> &cost, int rows, int cols, double unassigned_cost,
             std::vector<int> &row_to_col);

private:
  std::vector<double> padded_, u_, v_, min_slack_;
  std::vector<int> match_, way_;
  std::vector<char> used_;
};

} // namespace locomotion
