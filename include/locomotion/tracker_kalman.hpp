// SPDX-License-Identifier: LGPL-2.1-or-later
// Constant-velocity Kalman filter of a person's foot point on the ground plane.
#pragma once

#include <Eigen/Core>
#include <opencv2/video/tracking.hpp>

namespace locomotion
{

// Noise levels of the ground-plane filter (metres, seconds).
struct GroundKalmanNoise {
  // Standard deviation of a measured foot position (back-projection of the blob's bottom).
  double measurement_m = 0.1;
  // Standard deviation of the unmodelled acceleration (white-noise acceleration model).
  double acceleration_mps2 = 1.0;
  // Initial standard deviation of the velocity of a new track (people walk at up to ~2 m/s).
  double initial_speed_mps = 1.5;
};

// State (x, y, vx, vy) of one foot point; predict with the time step, then correct if seen.
class GroundKalman
{
public:
  // Starts at a measured position with zero velocity. Throws std::invalid_argument if a noise
  // level is not a positive finite number.
  GroundKalman(const Eigen::Vector2d &position, const GroundKalmanNoise &noise);
  // Move-only: a copy of cv::KalmanFilter would share its matrices.
  GroundKalman(GroundKalman &&) = default;
  GroundKalman &operator=(GroundKalman &&) = default;
  GroundKalman(const GroundKalman &) = delete;
  GroundKalman &operator=(const GroundKalman &) = delete;

  // Advances the state by dt seconds (dt >= 0); without a correction this is the prediction.
  void predict(double dt);
  // Squared Mahalanobis distance of a measured position from the predicted one.
  double mahalanobis2(const Eigen::Vector2d &measured) const;
  // Fuses a measured position.
  void correct(const Eigen::Vector2d &measured);

  Eigen::Vector2d position() const;
  Eigen::Vector2d velocity() const;
  // Standard deviation of the position estimate, the larger axis (metres).
  double position_sigma() const;

private:
  GroundKalmanNoise noise_;
  cv::KalmanFilter filter_;
  cv::Mat measurement_;
};

} // namespace locomotion
