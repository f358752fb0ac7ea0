// SPDX-License-Identifier: LGPL-2.1-or-later
// The ground-plane Kalman filter on trajectories of known motion.
#include "locomotion/tracker_kalman.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace locomotion;

TEST(GroundKalman, RecoversConstantVelocityFromNoisyPositions)
{
  const Eigen::Vector2d v(1.3 * std::cos(0.6), 1.3 * std::sin(0.6)), start(-2, 7);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 0.03);
  GroundKalman kf(start, {});
  const double dt = 1.0 / 30;
  for (int i = 1; i <= 150; ++i) {
    kf.predict(dt);
    kf.correct(start + v * i * dt + Eigen::Vector2d(noise(rng), noise(rng)));
  }
  EXPECT_LT((kf.velocity() - v).norm(), 0.1);
  EXPECT_LT((kf.position() - (start + v * 5.0)).norm(), 0.05);
  // Coasting one second continues the motion and grows the uncertainty.
  const double sigma = kf.position_sigma();
  for (int i = 0; i < 30; ++i)
    kf.predict(dt);
  EXPECT_LT((kf.position() - (start + v * 6.0)).norm(), 0.15);
  EXPECT_GT(kf.position_sigma(), 2 * sigma);
}

TEST(GroundKalman, MahalanobisDistanceUsesThePredictedSpread)
{
  GroundKalmanNoise n;
  n.measurement_m = 0.1;
  GroundKalman kf(Eigen::Vector2d(0, 5), n);
  kf.predict(0.0);
  // Right after the start the predicted position has variance 0.1² and the measurement 0.1²: a
  // point 0.2 m away is 0.2² / 0.02 = 2 squared sigmas off.
  EXPECT_NEAR(kf.mahalanobis2(Eigen::Vector2d(0.2, 5)), 2.0, 1e-9);
  EXPECT_NEAR(kf.mahalanobis2(Eigen::Vector2d(0, 5)), 0.0, 1e-12);
}

TEST(GroundKalman, RejectsBadInput)
{
  GroundKalmanNoise n;
  n.measurement_m = 0;
  EXPECT_THROW(GroundKalman(Eigen::Vector2d::Zero(), n), std::invalid_argument);
  GroundKalman kf(Eigen::Vector2d::Zero(), {});
  EXPECT_THROW(kf.predict(-0.1), std::invalid_argument);
  EXPECT_THROW(kf.correct(Eigen::Vector2d(std::nan(""), 0)), std::invalid_argument);
}
