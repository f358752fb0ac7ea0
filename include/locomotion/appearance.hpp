// SPDX-License-Identifier: LGPL-2.1-or-later
// A person's colour appearance: a hue-saturation-value histogram of their foreground pixels, for
// telling apart people whose positions alone do not (two people side by side, one passing the
// other).
#pragma once

#include <opencv2/core.hpp>

#include <array>

namespace locomotion
{

// Normalised histograms (each sums to 1; all zero when empty) over hue × saturation × value
// bins, one of the upper body and one of the legs: a red top over blue trousers and a blue top
// over red trousers have the same colours, not in the same places. Hue says most about clothes;
// the coarse value bins tell black from white among the greys, whose hue is noise.
struct Appearance {
  static constexpr int kHueBins = 8, kSatBins = 3, kValBins = 4;
  static constexpr int kBins = kHueBins * kSatBins * kValBins; // per part
  static constexpr int kParts = 2;                             // upper body, legs
  std::array<std::array<float, kBins>, kParts> bins{};
  std::array<int, kParts> part_pixels{}; // foreground pixels counted per part
  int pixels = 0;                        // in all (0: no appearance)

  bool empty() const { return pixels == 0; }
  // Bhattacharyya distance sqrt(1 - Σ sqrt(a b)) in [0, 1], the mean over the parts both have:
  // 0 for equal histograms, 1 for disjoint ones. Either empty, or no part in common: 0 (nothing
  // to tell).
  double distance(const Appearance &other) const;
  // Moves this histogram towards a newer one by `rate` (0-1), part by part; a part this one
  // lacks is taken as it is.
  void blend(const Appearance &newer, double rate);
};

// Measures appearances from one frame; keeps a scratch buffer.
class AppearanceMeter
{
public:
  // The appearance of the foreground (mask == 255) in frame_box (frame pixels), sampled every
  // `step` pixels; frame: 8-bit BGR (CV_8UC3) or BGRA/BGRx (CV_8UC4); mask: GRAY8,
  // mask_scale frame pixels per mask pixel. The head and the feet (top and bottom eighth of the
  // box) are left out: hair and shoes are alike for many people, and the feet meet the ground.
  // The upper body is the box's second to fourth eighths, the legs the fifth to seventh (the
  // hips are about half a person's height up).
  // Throws std::invalid_argument for another frame type or a non-positive scale or step.
  Appearance measure(const cv::Mat &frame, const cv::Mat &mask, double mask_scale,
                     const cv::Rect &frame_box, int step = 2);

private:
  cv::Mat hsv_buffer_;
};

} // namespace locomotion
