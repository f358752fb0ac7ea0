// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/synth_degrade.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>

namespace locomotion
{

namespace
{

cv::Mat shift_matrix(cv::Point2d d)
{
  return (cv::Mat_<double>(2, 3) << 1, 0, d.x, 0, 1, d.y);
}

} // namespace

Degrader::Degrader(const Degradations &settings, std::uint64_t seed)
    : settings_(settings), seed_(seed)
{
  cv::RNG rng(seed ^ 0x5DEECE66Dull);
  for (int i = 0; i < 4; ++i) {
    phase_[i] = rng.uniform(0.0, 2 * M_PI);
    rate_[i] = rng.uniform(0.05, 0.4); // radians per frame: a shake of a few frames' period
  }
}

cv::Point2d Degrader::jitter(int f) const
{
  if (settings_.jitter_px <= 0)
    return {0, 0};
  const double j = settings_.jitter_px;
  return {
      j * (0.6 * std::sin(rate_[0] * f + phase_[0]) + 0.4 * std::sin(rate_[1] * f + phase_[1])),
      j * (0.6 * std::sin(rate_[2] * f + phase_[2]) + 0.4 * std::sin(rate_[3] * f + phase_[3]))};
}

double Degrader::gain(int f) const
{
  if (settings_.flicker <= 0)
    return 1.0;
  cv::RNG rng(seed_ * 1000003u + std::uint64_t(f) * 7u + 1u);
  return 1.0 + settings_.flicker * rng.uniform(-1.0, 1.0);
}

cv::Mat3b Degrader::apply(const cv::Mat3f &frame, int index) const
{
  cv::Mat3f work = frame;
  const cv::Point2d shake = jitter(index);
  if (shake != cv::Point2d(0, 0)) {
    cv::Mat3f moved;
    cv::warpAffine(work, moved, shift_matrix(shake), work.size(), cv::INTER_LINEAR,
                   cv::BORDER_REFLECT);
    work = moved;
  }
  if (settings_.blur_sigma > 0) {
    cv::Mat3f blurred;
    cv::GaussianBlur(work, blurred, cv::Size(), settings_.blur_sigma);
    work = blurred;
  }
  const double g = gain(index);
  if (settings_.noise_sigma > 0) {
    cv::Mat3f noise(work.size());
    cv::RNG rng(seed_ * 2654435761u + std::uint64_t(index) * 97u + 3u);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, settings_.noise_sigma);
    work = work * g + noise;
  } else if (g != 1.0) {
    work = work * g;
  }
  cv::Mat3b out;
  work.convertTo(out, CV_8UC3); // saturating
  return out;
}

cv::Mat1b Degrader::shake_mask(const cv::Mat1b &mask, int index) const
{
  const cv::Point2d shake = jitter(index);
  if (shake == cv::Point2d(0, 0))
    return mask;
  cv::Mat1b moved;
  cv::warpAffine(mask, moved, shift_matrix(shake), mask.size(), cv::INTER_NEAREST,
                 cv::BORDER_CONSTANT, 0);
  return moved;
}

} // namespace locomotion
