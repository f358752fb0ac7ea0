// SPDX-License-Identifier: LGPL-2.1-or-later
// Image degradations of the scene generator: camera shake, blur, brightness flicker, noise.
#pragma once

#include "locomotion/synth_scene.hpp"

#include <opencv2/core.hpp>

#include <cstdint>

namespace locomotion
{

// Degrades rendered frames reproducibly: each frame's randomness depends only on the seed and
// the frame index, so frames can be rendered in any order.
class Degrader
{
public:
  Degrader(const Degradations &settings, std::uint64_t seed);

  // Camera shake of a frame (px): a smooth sum of two slow sines, up to jitter_px.
  cv::Point2d jitter(int frame) const;
  // Brightness gain of a frame (1 ± flicker).
  double gain(int frame) const;
  // Shakes, blurs, scales brightness and adds sensor noise to an RGB float frame (0-255);
  // returns 8-bit RGB.
  cv::Mat3b apply(const cv::Mat3f &frame, int index) const;
  // Moves a label mask with the frame's shake (nearest neighbour, so labels stay labels).
  cv::Mat1b shake_mask(const cv::Mat1b &mask, int index) const;

private:
  Degradations settings_;
  std::uint64_t seed_;
  double phase_[4] = {}, rate_[4] = {};
};

} // namespace locomotion
