// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/hfsm.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace locomotion
{

namespace
{

// Largest mean phase advance per frame the chain accepts: beyond it a frame skips most of a step
// and the phase is not observable any more.
constexpr double kMaxPhaseRate = 12.0;

void check_probability(double p, const char *name)
{
  if (!(p >= 0 && p <= 1))
    throw std::invalid_argument(std::string("HfsmParams.") + name +
                                " must be a probability in [0, 1], got " + std::to_string(p));
}

double binomial_pmf(int n, int k, double p)
{
  double coefficient = 1;
  for (int i = 1; i <= k; ++i)
    coefficient = coefficient * double(n - k + i) / double(i);
  return coefficient * std::pow(p, k) * std::pow(1 - p, n - k);
}

} // namespace

Hfsm::Hfsm(double walk_cycle_s, double run_cycle_s, double fps, const HfsmParams &params)
    : fps_(fps)
{
  if (!(fps > 0) || !std::isfinite(fps))
    throw std::invalid_argument("HFSM frame rate must be positive, got " + std::to_string(fps));
  if (!(walk_cycle_s > 0) || !(run_cycle_s > 0) || !std::isfinite(walk_cycle_s) ||
      !std::isfinite(run_cycle_s))
    throw std::invalid_argument("HFSM walk and run cycle durations must be positive seconds");
  check_probability(params.walk_to_run, "walk_to_run");
  check_probability(params.walk_to_stand, "walk_to_stand");
  check_probability(params.run_to_walk, "run_to_walk");
  check_probability(params.run_to_stand, "run_to_stand");
  check_probability(params.stand_to_run_fraction, "stand_to_run_fraction");
  if (params.walk_to_run + params.walk_to_stand > 1 || params.run_to_walk + params.run_to_stand > 1)
    throw std::invalid_argument("HfsmParams: the switch probabilities out of a mode must sum to "
                                "at most 1");
  if (!(params.max_mean_fraction > 0 && params.max_mean_fraction < 1))
    throw std::invalid_argument("HfsmParams.max_mean_fraction must be in (0, 1)");
  if (!(params.stand_duration_s * fps >= 1))
    throw std::invalid_argument("HfsmParams.stand_duration_s must last at least one frame (" +
                                std::to_string(1 / fps) + " s at this frame rate)");

  // The transitions are written for walking's and running's cycles and standing: a new mode
  // needs its own here (the model's part of adding one).
  static_assert(kModeCount == 3 && kCycleStates == 2 * kPhases,
                "Hfsm: give the new mode its transitions");
  dense_.setZero();
  const double cycle_s[2] = {walk_cycle_s, run_cycle_s};
  const double to_other[2] = {params.walk_to_run, params.run_to_walk};
  const double to_stand[2] = {params.walk_to_stand, params.run_to_stand};
  for (int m = 0; m < 2; ++m) {
    const double r = kPhases / (cycle_s[m] * fps);
    if (r > kMaxPhaseRate)
      throw std::invalid_argument(std::string("HFSM: ") + mode_name(Mode(m)) + " cycle of " +
                                  std::to_string(cycle_s[m]) + " s at " + std::to_string(fps) +
                                  " fps advances " + std::to_string(r) +
                                  " phases per frame; at most 12 are observable (raise the frame "
                                  "rate)");
    rate_[m] = r;
    reach_[m] = r <= 2 * params.max_mean_fraction
                    ? 2
                    : int(std::ceil(r / params.max_mean_fraction - 1e-12));
    const int reach = reach_[m];
    const double p = r / reach;
    const Mode other = m == 0 ? Mode::Run : Mode::Walk;
    for (int phase = 0; phase < kPhases; ++phase) {
      const int from = state_of(Mode(m), phase);
      const bool step_end = phase == 7 || phase == 15;
      const double stay = binomial_pmf(reach, 0, p);
      const double keep = step_end ? 1 - to_other[m] - to_stand[m] : 1.0;
      dense_(from, from) += stay;
      for (int jump = 1; jump <= reach; ++jump)
        dense_(from, state_of(Mode(m), (phase + jump) % kPhases)) +=
            keep * binomial_pmf(reach, jump, p);
      if (step_end) {
        const int next_step_start = phase == 7 ? 8 : 0;
        dense_(from, state_of(other, next_step_start)) += to_other[m] * (1 - stay);
        dense_(from, kStandState) += to_stand[m] * (1 - stay);
      }
    }
  }
  const double leave = 1 / (params.stand_duration_s * fps);
  dense_(kStandState, kStandState) = 1 - leave;
  for (int start : {0, 8}) {
    dense_(kStandState, state_of(Mode::Walk, start)) +=
        leave * (1 - params.stand_to_run_fraction) / 2;
    dense_(kStandState, state_of(Mode::Run, start)) += leave * params.stand_to_run_fraction / 2;
  }

  for (int i = 0; i < kStates; ++i)
    for (int j = 0; j < kStates; ++j)
      if (dense_(i, j) > 0) {
        predecessors_[j].push_back({i, std::log(dense_(i, j))});
        successors_[i].push_back({j, std::log(dense_(i, j))});
      }
  log_initial_.fill(-std::log(double(kStates)));
}

double Hfsm::phase_rate(Mode m) const
{
  if (m == Mode::Stand)
    return 0;
  return rate_[int(m)];
}

int Hfsm::reach(Mode m) const
{
  if (m == Mode::Stand)
    return 0;
  return reach_[int(m)];
}

} // namespace locomotion
