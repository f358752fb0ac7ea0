// SPDX-License-Identifier: LGPL-2.1-or-later
// Synthetic images shared by the core and the element tests (OpenCV only, header-only).
#pragma once

#include <opencv2/core.hpp>

#include <random>

namespace loco_test_images
{

// A textured static background: smooth gradients plus fixed noise, so MOG2 has variance to learn.
inline cv::Mat make_background(cv::Size size, unsigned seed = 1)
{
  cv::Mat bg(size, CV_8UC3);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> noise(-6, 6);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      auto &p = bg.at<cv::Vec3b>(y, x);
      p[0] = cv::saturate_cast<uchar>(80 + x / 4 + noise(rng));
      p[1] = cv::saturate_cast<uchar>(110 + y / 3 + noise(rng));
      p[2] = cv::saturate_cast<uchar>(140 - x / 5 + noise(rng));
    }
  return bg;
}

// A gray, tinted ground of 3 × 3 px tiles of random brightness 110-150 (standard deviation about
// 12 gray levels: texture a shadow leaves visible).
inline cv::Mat textured_ground(cv::Size size)
{
  std::mt19937 rng(21);
  std::uniform_int_distribution<int> level(110, 150);
  cv::Mat bg(size, CV_8UC3);
  for (int y = 0; y < size.height; y += 3)
    for (int x = 0; x < size.width; x += 3) {
      const double v = level(rng);
      bg(cv::Rect(x, y, 3, 3) & cv::Rect(0, 0, size.width, size.height))
          .setTo(cv::Scalar(v * 0.95, v, v * 1.05));
    }
  return bg;
}

// Intersection over union of mask == 255 and a rectangle (clipped to the mask).
inline double mask_iou(const cv::Mat &mask, const cv::Rect &r)
{
  cv::Mat truth = cv::Mat::zeros(mask.size(), CV_8U);
  truth(r & cv::Rect(0, 0, mask.cols, mask.rows)).setTo(255);
  const double inter = cv::countNonZero((mask == 255) & truth);
  const double uni = cv::countNonZero((mask == 255) | truth);
  return uni > 0 ? inter / uni : 0.0;
}

} // namespace loco_test_images
