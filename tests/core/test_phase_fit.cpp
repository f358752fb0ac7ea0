// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/phase_fit.hpp"

#include "locomotion/states.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <tuple>
#include <stdexcept>
#include <string>
#include <vector>

using namespace locomotion;

namespace
{

// Circular distance between two phases (16 per cycle).
double phase_distance(double a, double b)
{
  double d = std::fmod(std::fabs(a - b), double(kPhases));
  return std::min(d, kPhases - d);
}

// Decoded states of a person in `mode` whose true phase is b + k t: floor of it, mod 16.
std::vector<int> linear_states(Mode mode, double k, double b, int frames)
{
  std::vector<int> s;
  for (int t = 0; t < frames; ++t)
    s.push_back(state_of(mode, int(std::floor(std::fmod(b + k * t, double(kPhases))))));
  return s;
}

} // namespace

TEST(PhaseFit, ExactIntegerLinearPhasesWithWrapsAreReproduced)
{
  // One phase per frame from W4, and two per frame (the bypass link) from R11: several wraps.
  for (auto [mode, k, b] : {std::tuple{Mode::Walk, 1.0, 3.0}, std::tuple{Mode::Run, 2.0, 11.0}}) {
    const std::vector<int> states = linear_states(mode, k, b, 50);
    const PhaseFit fit = fit_phases(states);
    ASSERT_EQ(fit.phase.size(), states.size());
    for (std::size_t t = 0; t < states.size(); ++t) {
      // Circular: at a wrap the fit may land a rounding error below 16.
      EXPECT_LT(phase_distance(fit.phase[t], phase_of(states[t])), 1e-9) << "frame " << t;
      EXPECT_NEAR(fit.rate[t], k, 1e-12);
    }
  }
}

TEST(PhaseFit, FractionalRateIsRecoveredFromQuantisedPhases)
{
  // Walking at 16 / (1.1 s × 25 fps) phases per frame; floor() biases the phase by half a bin.
  const double k = 16 / (1.1 * 25), b = 5.2;
  const std::vector<int> states = linear_states(Mode::Walk, k, b, 200);
  const PhaseFit fit = fit_phases(states);
  double worst = 0;
  for (std::size_t t = 0; t < states.size(); ++t) {
    EXPECT_NEAR(fit.rate[t], k, 2e-3);
    worst = std::max(worst, phase_distance(fit.phase[t], b - 0.5 + k * double(t)));
    EXPECT_GE(fit.phase[t], 0);
    EXPECT_LT(fit.phase[t], kPhases);
  }
  EXPECT_LT(worst, 0.1);
  std::printf("fractional rate: fitted k %.5f (true %.5f), worst phase error %.4f\n", fit.rate[0],
              k, worst);
}

TEST(PhaseFit, OneStepBackIsJitterNotACycle)
{
  const double k = 0.6, b = 2.0;
  for (int where : {20, 25}) {
    std::vector<int> states = linear_states(Mode::Walk, k, b, 80);
    // A decoded phase falls back by one for a frame; at 25 the previous frame is W1, so the
    // jitter steps back across the origin (W1 → W16 → W2); the paper's rule would count two extra
    // cycles there, one here.
    const int p = phase_of(states[where - 1]);
    states[where] = state_of(Mode::Walk, (p + 15) % 16);
    ASSERT_LT(phase_distance(phase_of(states[where]), std::floor(b + k * where)), 2.1);
    const PhaseFit fit = fit_phases(states);
    EXPECT_NEAR(fit.rate[0], k, 0.01) << "jitter at " << where;
    for (std::size_t t = 0; t < states.size(); ++t)
      EXPECT_LT(phase_distance(fit.phase[t], b - 0.5 + k * double(t)), 0.3) << "frame " << t;
  }
  // Check the origin case really crosses it.
  std::vector<int> states = linear_states(Mode::Walk, k, b, 80);
  EXPECT_EQ(phase_of(states[24]), 0);
}

TEST(PhaseFit, WalkRunAndStandSegmentsAreFittedSeparately)
{
  const double kw = 0.58, kr = 0.91;
  std::vector<int> states = linear_states(Mode::Walk, kw, 1.0, 60);
  const std::vector<int> run = linear_states(Mode::Run, kr, 7.0, 40);
  states.insert(states.end(), run.begin(), run.end());
  states.insert(states.end(), 15, kStandState);
  const std::vector<int> walk_again = linear_states(Mode::Walk, 0.4, 0.0, 30);
  states.insert(states.end(), walk_again.begin(), walk_again.end());

  const PhaseFit fit = fit_phases(states);
  ASSERT_EQ(fit.rate.size(), states.size());
  for (int t = 0; t < 60; ++t) {
    EXPECT_NEAR(fit.rate[t], kw, 5e-3) << t;
    EXPECT_LT(phase_distance(fit.phase[t], 0.5 + kw * t), 0.15) << t;
  }
  for (int t = 60; t < 100; ++t) {
    EXPECT_NEAR(fit.rate[t], kr, 5e-3) << t;
    EXPECT_LT(phase_distance(fit.phase[t], 6.5 + kr * (t - 60)), 0.15) << t;
  }
  for (int t = 100; t < 115; ++t) {
    EXPECT_EQ(fit.phase[t], 0);
    EXPECT_EQ(fit.rate[t], 0);
  }
  for (int t = 115; t < 145; ++t)
    EXPECT_NEAR(fit.rate[t], 0.4, 1e-2) << t;
}

TEST(PhaseFit, ShortSegmentsKeepTheirDecodedPhases)
{
  // 20 walking frames, 5 running frames with a ragged phase, then walking again.
  std::vector<int> states = linear_states(Mode::Walk, 0.5, 0.0, 20);
  for (int p : {3, 5, 4, 7, 8})
    states.push_back(state_of(Mode::Run, p));
  const std::vector<int> more = linear_states(Mode::Walk, 0.5, 8.0, 10);
  states.insert(states.end(), more.begin(), more.end());
  const PhaseFit fit = fit_phases(states, 8);
  const double kept[] = {3, 5, 4, 7, 8};
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(fit.phase[20 + i], kept[i]);
    EXPECT_EQ(fit.rate[20 + i], 0);
  }
  EXPECT_NEAR(fit.rate[0], 0.5, 0.02);
  EXPECT_NEAR(fit.rate[30], 0.5, 0.05);
  // With min_frames above the walk segments too, everything is kept.
  const PhaseFit kept_all = fit_phases(states, 40);
  for (std::size_t t = 0; t < states.size(); ++t)
    EXPECT_EQ(kept_all.phase[t], phase_of(states[t]));
}

TEST(PhaseFit, BadInputThrowsWithAClearMessage)
{
  EXPECT_TRUE(fit_phases({}).phase.empty());
  try {
    fit_phases({0, 1, 33});
    ADD_FAILURE() << "state 33 was accepted";
  } catch (const std::invalid_argument &e) {
    EXPECT_NE(std::string(e.what()).find("frame 2 has state 33"), std::string::npos) << e.what();
  }
  EXPECT_THROW(fit_phases({-1}), std::invalid_argument);
  EXPECT_THROW(fit_phases({0, 1}, 1), std::invalid_argument);
}

// A decoded path that stalls for a whole cycle in the middle of a long walk: one line for the
// segment is tilted off everywhere; lines through ±27 frames follow the path except near the
// stall.
TEST(PhaseFit, LocalWindowsSurviveACycleLostInALongSegment)
{
  const double k = 16 / (1.078 * 25);
  std::vector<int> states = linear_states(Mode::Walk, k, 2.0, 150);
  // Frames 150..176 stuck in W8, then the walk goes on one cycle behind where it was heading.
  states.insert(states.end(), 27, state_of(Mode::Walk, 8));
  const std::vector<int> after = linear_states(Mode::Walk, k, 8.0, 150);
  states.insert(states.end(), after.begin(), after.end());
  // True phase (of the path, away from the stall) and how far each fit strays from it.
  auto error = [&](const PhaseFit &fit, int from, int to) {
    double worst = 0;
    for (int t = from; t < to; ++t)
      worst = std::max(worst, phase_distance(fit.phase[size_t(t)], phase_of(states[size_t(t)])));
    return worst;
  };
  const PhaseFit whole = fit_phases(states), local = fit_phases(states, 8, 27);
  std::printf("worst error away from the stall: one line %.2f, local lines %.2f phases\n",
              std::max(error(whole, 0, 120), error(whole, 210, 327)),
              std::max(error(local, 0, 120), error(local, 210, 327)));
  EXPECT_GT(std::max(error(whole, 0, 120), error(whole, 210, 327)), 2.0);
  EXPECT_LT(error(local, 0, 120), 1.0);
  EXPECT_LT(error(local, 210, 327), 1.0);
  for (int t : {10, 100, 250})
    EXPECT_NEAR(local.rate[size_t(t)], k, 0.02);
}
