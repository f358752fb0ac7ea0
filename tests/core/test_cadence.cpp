// SPDX-License-Identifier: LGPL-2.1-or-later
// CadenceMeter against phases that turn at known rates.
#include "locomotion/cadence.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

using locomotion::CadenceMeter;

namespace
{
double wrap(double phi)
{
  return phi - std::floor(phi);
}
} // namespace

TEST(CadenceMeter, MeasuresStepsPerMinuteOfAPhaseThatTurns)
{
  // 1.25 cycles per second at 25 fps: 150 steps per minute, across the phase's wraps.
  CadenceMeter meter(50, 12);
  double cadence = 0;
  for (int f = 0; f < 100; ++f) {
    cadence = meter.push(f, true, wrap(0.3 + 1.25 * f / 25.0), 25.0);
    if (f < 11)
      EXPECT_EQ(cadence, 0) << "unknown before min_frames, frame " << f;
  }
  EXPECT_NEAR(cadence, 150.0, 1e-6);
}

TEST(CadenceMeter, FollowsAChangeOfCadenceWithinItsWindow)
{
  CadenceMeter meter(50, 12);
  double cadence = 0;
  double phi = 0;
  for (int f = 0; f < 200; ++f) {
    phi += (f < 100 ? 0.9 : 1.4) / 25.0; // a walk, then a run
    cadence = meter.push(f, true, wrap(phi), 25.0);
    if (f == 99)
      EXPECT_NEAR(cadence, 108.0, 1e-6);
  }
  EXPECT_NEAR(cadence, 168.0, 1e-6) << "the window holds only the run's frames";
}

TEST(CadenceMeter, StandingAndGapsStartAgain)
{
  CadenceMeter meter(50, 12);
  for (int f = 0; f < 30; ++f)
    meter.push(f, true, wrap(f / 25.0), 25.0);
  EXPECT_EQ(meter.push(30, false, 0.0, 25.0), 0) << "standing";
  // Moving again: unknown for min_frames, then the new rate only.
  for (int f = 31; f < 42; ++f)
    EXPECT_EQ(meter.push(f, true, wrap(2.0 * f / 25.0), 25.0), 0);
  EXPECT_NEAR(meter.push(42, true, wrap(2.0 * 42 / 25.0), 25.0), 240.0, 1e-6);
  // A frame number that skips (the person was lost) starts again as well.
  EXPECT_EQ(meter.push(60, true, 0.5, 25.0), 0);
}

TEST(CadenceMeter, NeverNegativeAndRefusesBadWindows)
{
  CadenceMeter meter(10, 3);
  double cadence = 1;
  for (int f = 0; f < 20; ++f)
    cadence = meter.push(f, true, wrap(1.0 - 0.02 * f), 25.0); // a phase that goes back
  EXPECT_EQ(cadence, 0);
  EXPECT_THROW(CadenceMeter(1, 1), std::invalid_argument);
  EXPECT_THROW(CadenceMeter(10, 1), std::invalid_argument);
  EXPECT_THROW(CadenceMeter(10, 11), std::invalid_argument);
}
