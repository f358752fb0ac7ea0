// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/phase_fit.hpp"

#include "locomotion/states.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace locomotion
{

namespace
{

// Half a cycle: steps beyond it are read the other way round the circle.
constexpr int kHalfCycle = kPhases / 2;

// x mod 16 in [0, 16).
double wrap_phase(double x)
{
  double p = std::fmod(x, double(kPhases));
  if (p < 0)
    p += kPhases;
  // fmod of a value just below a multiple of 16 may round up to 16 after the shift.
  return p >= kPhases ? 0.0 : p;
}

// Fits frames [begin, end) of one walk/run segment into fit.
void fit_segment(const std::vector<int> &states, std::size_t begin, std::size_t end, int min_frames,
                 int window, PhaseFit &fit)
{
  const std::size_t n = end - begin;
  if (n < std::size_t(min_frames)) {
    for (std::size_t t = begin; t < end; ++t)
      fit.phase[t] = phase_of(states[t]);
    return;
  }
  // Unwrapped phase p' against time relative to the segment start (better conditioned).
  const Eigen::Index rows = static_cast<Eigen::Index>(n);
  Eigen::MatrixXd design(rows, 2);
  Eigen::VectorXd unwrapped(rows);
  int previous_phase = phase_of(states[begin]);
  double value = previous_phase;
  for (std::size_t i = 0; i < n; ++i) {
    const int p = phase_of(states[begin + i]);
    int step = p - previous_phase;
    if (step < -kHalfCycle)
      step += kPhases;
    else if (step > kHalfCycle)
      step -= kPhases;
    value += step;
    previous_phase = p;
    unwrapped(Eigen::Index(i)) = value;
    design(Eigen::Index(i), 0) = double(i);
    design(Eigen::Index(i), 1) = 1.0;
  }
  if (window <= 0 || n <= std::size_t(2 * window + 1)) {
    const Eigen::Vector2d kb = design.colPivHouseholderQr().solve(unwrapped);
    for (std::size_t i = 0; i < n; ++i) {
      fit.phase[begin + i] = wrap_phase(kb(0) * double(i) + kb(1));
      fit.rate[begin + i] = kb(0);
    }
    return;
  }
  // A line per frame through the frames within ±window of it (clipped to the segment), from
  // running sums: a stall of the decoded path, or a change of cadence, then only bends the fit
  // near it instead of tilting the whole segment's line.
  const std::size_t w = std::size_t(window);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t lo = i > w ? i - w : 0, hi = std::min(n - 1, i + w);
    const Eigen::Index len = Eigen::Index(hi - lo + 1);
    const Eigen::Vector2d kb = design.middleRows(Eigen::Index(lo), len)
                                   .colPivHouseholderQr()
                                   .solve(unwrapped.segment(Eigen::Index(lo), len));
    fit.phase[begin + i] = wrap_phase(kb(0) * double(i) + kb(1));
    fit.rate[begin + i] = kb(0);
  }
}

} // namespace

PhaseFit fit_phases(const std::vector<int> &states, int min_frames, int window)
{
  if (min_frames < 2)
    throw std::invalid_argument("fit_phases: min_frames must be at least 2 (a line needs two "
                                "frames), got " +
                                std::to_string(min_frames));
  for (std::size_t t = 0; t < states.size(); ++t)
    if (states[t] < 0 || states[t] >= kStates)
      throw std::invalid_argument("fit_phases: frame " + std::to_string(t) + " has state " +
                                  std::to_string(states[t]) + "; states are 0..32");

  PhaseFit fit;
  fit.phase.assign(states.size(), 0.0);
  fit.rate.assign(states.size(), 0.0);
  std::size_t begin = 0;
  while (begin < states.size()) {
    const Mode mode = mode_of(states[begin]);
    std::size_t end = begin + 1;
    while (end < states.size() && mode_of(states[end]) == mode)
      ++end;
    if (mode != Mode::Stand)
      fit_segment(states, begin, end, min_frames, window, fit);
    begin = end;
  }
  return fit;
}

} // namespace locomotion
