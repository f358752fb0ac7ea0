// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/tracker_kalman.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <stdexcept>
#include <string>

namespace locomotion
{

namespace
{

void check_positive(double value, const char *name)
{
  if (!(value > 0) || !std::isfinite(value))
    throw std::invalid_argument(std::string("ground Kalman filter: ") + name +
                                " must be a positive number, got " + std::to_string(value));
}

} // namespace

GroundKalman::GroundKalman(const Eigen::Vector2d &position, const GroundKalmanNoise &noise)
    : noise_(noise), filter_(4, 2, 0, CV_64F), measurement_(2, 1, CV_64F)
{
  check_positive(noise.measurement_m, "measurement noise (m)");
  check_positive(noise.acceleration_mps2, "acceleration noise (m/s²)");
  check_positive(noise.initial_speed_mps, "initial speed uncertainty (m/s)");
  if (!position.allFinite())
    throw std::invalid_argument("ground Kalman filter: the initial position is not finite");
  cv::setIdentity(filter_.transitionMatrix);
  filter_.measurementMatrix = cv::Mat::zeros(2, 4, CV_64F);
  filter_.measurementMatrix.at<double>(0, 0) = 1;
  filter_.measurementMatrix.at<double>(1, 1) = 1;
  cv::setIdentity(filter_.measurementNoiseCov,
                  cv::Scalar::all(noise.measurement_m * noise.measurement_m));
  filter_.processNoiseCov = cv::Mat::zeros(4, 4, CV_64F);
  filter_.statePost = (cv::Mat_<double>(4, 1) << position.x(), position.y(), 0, 0);
  filter_.errorCovPost = cv::Mat::zeros(4, 4, CV_64F);
  const double p = noise.measurement_m * noise.measurement_m;
  const double v = noise.initial_speed_mps * noise.initial_speed_mps;
  filter_.errorCovPost.at<double>(0, 0) = p;
  filter_.errorCovPost.at<double>(1, 1) = p;
  filter_.errorCovPost.at<double>(2, 2) = v;
  filter_.errorCovPost.at<double>(3, 3) = v;
  filter_.statePost.copyTo(filter_.statePre);
  filter_.errorCovPost.copyTo(filter_.errorCovPre);
}

void GroundKalman::predict(double dt)
{
  if (!(dt >= 0) || !std::isfinite(dt))
    throw std::invalid_argument("ground Kalman filter: time step must be >= 0, got " +
                                std::to_string(dt));
  cv::Mat &f = filter_.transitionMatrix;
  f.at<double>(0, 2) = dt;
  f.at<double>(1, 3) = dt;
  // Discrete white-noise acceleration: Q = q [dt⁴/4 dt³/2; dt³/2 dt²] per axis.
  const double q = noise_.acceleration_mps2 * noise_.acceleration_mps2;
  const double dt2 = dt * dt, dt3 = dt2 * dt, dt4 = dt3 * dt;
  cv::Mat &qm = filter_.processNoiseCov;
  for (int axis = 0; axis < 2; ++axis) {
    qm.at<double>(axis, axis) = q * dt4 / 4;
    qm.at<double>(axis, axis + 2) = q * dt3 / 2;
    qm.at<double>(axis + 2, axis) = q * dt3 / 2;
    qm.at<double>(axis + 2, axis + 2) = q * dt2;
  }
  // OpenCV copies the prediction into statePost/errorCovPost, so coasting needs no correction.
  filter_.predict();
}

double GroundKalman::mahalanobis2(const Eigen::Vector2d &measured) const
{
  const cv::Mat &p = filter_.errorCovPre;
  const double r = noise_.measurement_m * noise_.measurement_m;
  // Innovation covariance S = H P Hᵀ + R, the position block of P plus R.
  Eigen::Matrix2d s;
  s << p.at<double>(0, 0) + r, p.at<double>(0, 1), p.at<double>(1, 0), p.at<double>(1, 1) + r;
  const Eigen::Vector2d d =
      measured - Eigen::Vector2d(filter_.statePre.at<double>(0), filter_.statePre.at<double>(1));
  return d.dot(s.ldlt().solve(d));
}

void GroundKalman::correct(const Eigen::Vector2d &measured)
{
  if (!measured.allFinite())
    throw std::invalid_argument("ground Kalman filter: the measured position is not finite");
  measurement_.at<double>(0) = measured.x();
  measurement_.at<double>(1) = measured.y();
  filter_.correct(measurement_);
}

Eigen::Vector2d GroundKalman::position() const
{
  return {filter_.statePost.at<double>(0), filter_.statePost.at<double>(1)};
}

Eigen::Vector2d GroundKalman::velocity() const
{
  return {filter_.statePost.at<double>(2), filter_.statePost.at<double>(3)};
}

double GroundKalman::position_sigma() const
{
  const cv::Mat &p = filter_.errorCovPost;
  Eigen::Matrix2d c;
  c << p.at<double>(0, 0), p.at<double>(0, 1), p.at<double>(1, 0), p.at<double>(1, 1);
  return std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(c).eigenvalues().maxCoeff());
}

} // namespace locomotion
