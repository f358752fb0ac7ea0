// SPDX-License-Identifier: LGPL-2.1-or-later
// The hierarchical finite state machine of the paper's Fig. 1: the prior motion model that
// Viterbi decoding runs in.
#pragma once

#include "locomotion/states.hpp"

#include <Eigen/Core>

#include <array>
#include <vector>

namespace locomotion
{

// Documented parameters of the HFSM besides the cycle durations and the frame rate.
//
// Within walk and run, a frame advances the phase by a random jump J of 0 (self link), 1 (next),
// 2 (bypass) or, at high phase rates, more. J is binomial, Binomial(reach, r / reach), so its
// mean is exactly r = 16 / (cycle duration × fps) phases per frame and the expected time per cycle
// is the cycle duration. reach is 2 (self, next, bypass as in the paper) while
// r <= max_mean_fraction × 2; above that (e.g. walking at 7 fps, running at 10 fps: r > 1.5),
// reach grows to ceil(r / max_mean_fraction) so the self and short links keep some probability
// and the chain can still follow a person slightly slower than the model.
//
// Mode changes happen only at step boundaries: the end states of the two steps (phases 7 and 15,
// W8/W16 and R8/R16) link to the start state of the other mode's next step (phase 7 → 8 and
// 15 → 0, so the leading leg carries over) and to standing; standing links to the start states
// of both steps (phases 0 and 8) of walk and run. When a person leaves an end state (with the
// probability of moving forward), the switch probabilities below are the chance that the move is
// a mode change, so they are per step and do not depend on the frame rate.
struct HfsmParams {
  // Probability that leaving a walking end state switches to running / to standing.
  double walk_to_run = 0.02;
  double walk_to_stand = 0.05;
  // Probability that leaving a running end state switches to walking / to standing.
  double run_to_walk = 0.05;
  double run_to_stand = 0.02;
  // Expected time standing, seconds: standing's self link is 1 - 1 / (duration × fps).
  double stand_duration_s = 3.0;
  // Of the probability of leaving standing, the fraction that starts running (rest walks).
  double stand_to_run_fraction = 0.1;
  // Largest mean jump, as a fraction of the reach, before the reach is extended (see above).
  double max_mean_fraction = 0.75;
};

// One link into a state: the predecessor and log A[from][to].
struct Transition {
  int from = 0;
  double log_p = 0;
};

// The HFSM for one stream: 33 states, log transition probabilities laid out for Viterbi.
class Hfsm
{
public:
  // Throws std::invalid_argument for non-positive durations or frame rate, or parameters that are
  // not probabilities.
  Hfsm(double walk_cycle_s, double run_cycle_s, double fps, const HfsmParams &params = {});

  // Links into state j (each predecessor once), for Viterbi's max over predecessors.
  const std::vector<Transition> &predecessors(int j) const { return predecessors_.at(j); }
  // Links out of state i (Transition::from holds the successor here), for simulation.
  const std::vector<Transition> &successors(int i) const { return successors_.at(i); }
  // log of the initial distribution (uniform over all 33 states, as the paper).
  const std::array<double, kStates> &log_initial() const { return log_initial_; }
  // A[from][to] (not log), dense; for tests and inspection.
  double probability(int from, int to) const { return dense_(from, to); }
  const Eigen::Matrix<double, kStates, kStates> &dense() const { return dense_; }
  // Expected phases advanced per frame and the longest forward jump within walk or run.
  double phase_rate(Mode m) const;
  int reach(Mode m) const;
  double fps() const { return fps_; }

private:
  double fps_;
  double rate_[2];
  int reach_[2];
  Eigen::Matrix<double, kStates, kStates> dense_;
  std::array<std::vector<Transition>, kStates> predecessors_, successors_;
  std::array<double, kStates> log_initial_;
};

} // namespace locomotion
