// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/speed_prior.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace locomotion;

namespace
{

Mode most_likely(const SpeedPrior &prior, double v)
{
  Mode best = Mode::Walk;
  for (Mode m : {Mode::Run, Mode::Stand})
    if (prior.log_p(m, v) > prior.log_p(best, v))
      best = m;
  return best;
}

} // namespace

TEST(SpeedPrior, SpeedsFavourTheirModes)
{
  const SpeedPrior prior;
  for (double walking : {1.0, 1.2, 1.37, 1.6})
    EXPECT_EQ(most_likely(prior, walking), Mode::Walk) << walking << " m/s";
  for (double running : {3.0, 3.5, 4.5})
    EXPECT_EQ(most_likely(prior, running), Mode::Run) << running << " m/s";
  EXPECT_EQ(most_likely(prior, 0.05), Mode::Stand);
  EXPECT_EQ(most_likely(prior, 0.0), Mode::Stand);
}

TEST(SpeedPrior, DensitiesIntegrateToOne)
{
  const SpeedPrior prior;
  for (Mode m : {Mode::Walk, Mode::Run, Mode::Stand}) {
    double integral = 0;
    const double dv = 1e-4;
    for (double v = dv / 2; v < 15; v += dv)
      integral += std::exp(prior.log_p(m, v)) * dv;
    EXPECT_NEAR(integral, 1.0, 1e-4) << mode_name(m);
  }
}

TEST(SpeedPrior, DisabledPriorIsFlat)
{
  SpeedPriorParams params;
  params.enabled = false;
  const SpeedPrior prior(params);
  for (Mode m : {Mode::Walk, Mode::Run, Mode::Stand})
    for (double v : {0.0, 1.3, 3.5})
      EXPECT_EQ(prior.log_p(m, v), 0.0);
}

// The weight scales every mode's log density alike: the ranking of the modes at a speed stays,
// the margin between them shrinks (weight 0: no say at all).
TEST(SpeedPrior, WeightScalesTheLogDensity)
{
  const SpeedPrior full;
  for (double w : {0.0, 0.25, 2.0}) {
    SpeedPriorParams params;
    params.weight = w;
    const SpeedPrior weighted(params);
    for (Mode m : {Mode::Walk, Mode::Run, Mode::Stand})
      for (double v : {0.0, 0.4, 1.3, 2.0, 3.5})
        EXPECT_NEAR(weighted.log_p(m, v), w * full.log_p(m, v), 1e-12)
            << mode_name(m) << " at " << v << " m/s, weight " << w;
  }
}

TEST(SpeedPrior, RejectsBadInput)
{
  const SpeedPrior prior;
  EXPECT_THROW(prior.log_p(Mode::Walk, -0.1), std::invalid_argument);
  EXPECT_THROW(prior.log_p(Mode::Walk, std::nan("")), std::invalid_argument);
  SpeedPriorParams params;
  params.walk_sd = 0;
  EXPECT_THROW(SpeedPrior{params}, std::invalid_argument);
  for (double w : {-0.1, std::nan(""), HUGE_VAL}) {
    SpeedPriorParams weighted;
    weighted.weight = w;
    EXPECT_THROW(SpeedPrior{weighted}, std::invalid_argument) << "weight " << w;
  }
}
