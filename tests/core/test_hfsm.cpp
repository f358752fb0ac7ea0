// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/hfsm.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

using namespace locomotion;

namespace
{

constexpr double kWalkCycle = 1.1, kRunCycle = 0.7;

bool step_end(int state)
{
  return state == kStandState || phase_of(state) % 8 == 7;
}
bool step_start(int state)
{
  return state == kStandState || phase_of(state) % 8 == 0;
}

// Samples the chain's next state from its links.
class Simulator
{
public:
  Simulator(const Hfsm &hfsm, unsigned seed) : rng_(seed)
  {
    for (int i = 0; i < kStates; ++i) {
      std::vector<double> weights;
      for (const Transition &t : hfsm.successors(i)) {
        targets_[i].push_back(t.from);
        weights.push_back(std::exp(t.log_p));
      }
      sample_[i] = std::discrete_distribution<int>(weights.begin(), weights.end());
    }
  }
  int next(int state) { return targets_[state][sample_[state](rng_)]; }

private:
  std::mt19937 rng_;
  std::array<std::vector<int>, kStates> targets_;
  std::array<std::discrete_distribution<int>, kStates> sample_;
};

} // namespace

TEST(Hfsm, RowsSumToOne)
{
  for (double fps : {5.0, 7.0, 10.0, 25.0, 30.0, 60.0, 120.0}) {
    const Hfsm hfsm(kWalkCycle, kRunCycle, fps);
    for (int i = 0; i < kStates; ++i) {
      EXPECT_NEAR(hfsm.dense().row(i).sum(), 1.0, 1e-12) << "state " << i << " at " << fps;
      EXPECT_GE(hfsm.dense().row(i).minCoeff(), 0.0);
    }
  }
}

TEST(Hfsm, LogLinksMatchTheDenseMatrix)
{
  const Hfsm hfsm(kWalkCycle, kRunCycle, 25);
  int links = 0;
  for (int j = 0; j < kStates; ++j)
    for (const Transition &t : hfsm.predecessors(j)) {
      EXPECT_NEAR(std::exp(t.log_p), hfsm.probability(t.from, j), 1e-15);
      ++links;
    }
  EXPECT_EQ(links, (hfsm.dense().array() > 0).count());
  double initial = 0;
  for (double l : hfsm.log_initial())
    initial += std::exp(l);
  EXPECT_NEAR(initial, 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(hfsm.log_initial()[0], hfsm.log_initial()[kStandState]);
}

TEST(Hfsm, PaperLinksAtOrdinaryRates)
{
  // Walking at 25 fps: 0.58 phases per frame, self, next and bypass links only.
  const Hfsm hfsm(kWalkCycle, kRunCycle, 25);
  EXPECT_EQ(hfsm.reach(Mode::Walk), 2);
  EXPECT_NEAR(hfsm.phase_rate(Mode::Walk), 16 / (kWalkCycle * 25), 1e-12);
  const int w3 = state_of(Mode::Walk, 2);
  EXPECT_GT(hfsm.probability(w3, w3), 0);
  EXPECT_GT(hfsm.probability(w3, w3 + 1), 0);
  EXPECT_GT(hfsm.probability(w3, w3 + 2), 0);
  EXPECT_EQ(hfsm.probability(w3, w3 + 3), 0);
  // The last phase wraps to the first of the same mode.
  EXPECT_GT(hfsm.probability(state_of(Mode::Walk, 15), state_of(Mode::Walk, 0)), 0);
  EXPECT_GT(hfsm.probability(state_of(Mode::Walk, 15), state_of(Mode::Walk, 1)), 0);
}

TEST(Hfsm, LongerJumpsWhenTheRateExceedsTheBypass)
{
  // Running at 10 fps: 16 / 7 = 2.3 phases per frame, more than self/next/bypass can give.
  const Hfsm hfsm(kWalkCycle, kRunCycle, 10);
  EXPECT_GT(hfsm.phase_rate(Mode::Run), 2);
  EXPECT_GE(hfsm.reach(Mode::Run), 3);
  const int r2 = state_of(Mode::Run, 1);
  EXPECT_GT(hfsm.probability(r2, r2 + 3), 0);
  EXPECT_GT(hfsm.probability(r2, r2), 0); // the self link survives
}

TEST(Hfsm, ModeChangesOnlyAtStepBoundaries)
{
  for (double fps : {7.0, 10.0, 25.0, 60.0}) {
    const Hfsm hfsm(kWalkCycle, kRunCycle, fps);
    int changes = 0;
    for (int i = 0; i < kStates; ++i)
      for (int j = 0; j < kStates; ++j) {
        if (hfsm.probability(i, j) == 0 || mode_of(i) == mode_of(j))
          continue;
        ++changes;
        EXPECT_TRUE(step_end(i)) << i << " -> " << j << " at " << fps << " fps";
        EXPECT_TRUE(step_start(j)) << i << " -> " << j << " at " << fps << " fps";
      }
    // W8, W16, R8, R16 to the other mode and to standing; standing to 4 start states.
    EXPECT_EQ(changes, 4 * 2 + 4);
  }
}

TEST(Hfsm, LeadingLegCarriesOverAModeChange)
{
  const Hfsm hfsm(kWalkCycle, kRunCycle, 25);
  EXPECT_GT(hfsm.probability(state_of(Mode::Walk, 7), state_of(Mode::Run, 8)), 0);
  EXPECT_EQ(hfsm.probability(state_of(Mode::Walk, 7), state_of(Mode::Run, 0)), 0);
  EXPECT_GT(hfsm.probability(state_of(Mode::Run, 15), state_of(Mode::Walk, 0)), 0);
  EXPECT_GT(hfsm.probability(kStandState, state_of(Mode::Walk, 8)), 0);
  EXPECT_GT(hfsm.probability(kStandState, state_of(Mode::Run, 0)), 0);
}

TEST(Hfsm, SimulatedCycleTimeMatchesTheModelDuration)
{
  for (double fps : {10.0, 25.0, 30.0, 60.0}) {
    const Hfsm hfsm(kWalkCycle, kRunCycle, fps);
    for (Mode mode : {Mode::Walk, Mode::Run}) {
      Simulator chain(hfsm, 12345);
      const double duration = mode == Mode::Walk ? kWalkCycle : kRunCycle;
      // Count frames and phases advanced while the chain stays in `mode`, restarting it in the
      // mode whenever it leaves, until 2000 cycles have been seen.
      long frames = 0, phases = 0;
      int state = state_of(mode, 0);
      while (phases < 2000L * kPhases) {
        const int next = chain.next(state);
        if (mode_of(next) != mode) {
          state = state_of(mode, 0);
          continue;
        }
        phases += (phase_of(next) - phase_of(state) + kPhases) % kPhases;
        ++frames;
        state = next;
      }
      const double cycle_s = double(frames) / (double(phases) / kPhases) / fps;
      RecordProperty(std::string(mode_name(mode)) + "_cycle_s_at_" + std::to_string(int(fps)),
                     std::to_string(cycle_s));
      EXPECT_NEAR(cycle_s / duration, 1.0, 0.05)
          << mode_name(mode) << " at " << fps << " fps: " << cycle_s << " s per cycle";
    }
  }
}

TEST(Hfsm, SimulatedStandingLastsTheExpectedDuration)
{
  HfsmParams params;
  params.stand_duration_s = 2.0;
  const Hfsm hfsm(kWalkCycle, kRunCycle, 25, params);
  Simulator chain(hfsm, 7);
  long frames = 0;
  const int bouts = 4000;
  for (int b = 0; b < bouts; ++b) {
    int state = kStandState;
    do {
      ++frames;
      state = chain.next(state);
    } while (state == kStandState);
  }
  EXPECT_NEAR(double(frames) / bouts / 25, 2.0, 0.1);
}

TEST(Hfsm, RejectsBadParameters)
{
  EXPECT_THROW(Hfsm(kWalkCycle, kRunCycle, 0), std::invalid_argument);
  EXPECT_THROW(Hfsm(0, kRunCycle, 25), std::invalid_argument);
  EXPECT_THROW(Hfsm(kWalkCycle, -1, 25), std::invalid_argument);
  HfsmParams p;
  p.walk_to_run = 0.7;
  p.walk_to_stand = 0.5;
  EXPECT_THROW(Hfsm(kWalkCycle, kRunCycle, 25, p), std::invalid_argument);
  p = {};
  p.run_to_stand = 1.5;
  EXPECT_THROW(Hfsm(kWalkCycle, kRunCycle, 25, p), std::invalid_argument);
  p = {};
  p.stand_duration_s = 0.01;
  EXPECT_THROW(Hfsm(kWalkCycle, kRunCycle, 25, p), std::invalid_argument);
  // A run cycle of 0.7 s at 1 fps would advance 23 phases per frame: unobservable.
  EXPECT_THROW(Hfsm(kWalkCycle, kRunCycle, 1), std::invalid_argument);
}
