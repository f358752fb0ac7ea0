// SPDX-License-Identifier: LGPL-2.1-or-later
// Rendering a scene frame by frame: background, shadows, people in depth order, degradations,
// and the frame's ground truth.
#pragma once

#include "locomotion/synth_background.hpp"
#include "locomotion/synth_degrade.hpp"
#include "locomotion/synth_motion.hpp"
#include "locomotion/synth_scene.hpp"
#include "locomotion/synth_truth.hpp"

#include <opencv2/core.hpp>

#include <vector>

namespace locomotion
{

// One rendered frame: the picture, what is true about it, and whose pixel each pixel is.
struct RenderedFrame {
  cv::Mat3b bgr; // 8-bit BGR (OpenCV's order, ready for cv::VideoWriter and cv::imwrite)
  TruthFrame truth;
  cv::Mat1b labels; // track id of the person seen at each pixel, 0 for background
};

// Renders the frames of a scene; the people's motion is simulated once, on construction.
class SceneRenderer
{
public:
  // Loads the clips and simulates everyone; throws std::runtime_error for unusable clips.
  explicit SceneRenderer(const Scene &scene);

  int frame_count() const { return scene_.frame_count(); }
  const Scene &scene() const { return scene_; }
  // States of person p (scene order) at every frame.
  const std::vector<PersonState> &states(size_t p) const { return states_.at(p); }

  // Renders frame i (0 <= i < frame_count()). The jitter of the degradations moves the picture,
  // the labels and the truth's pixel coordinates together.
  RenderedFrame render(int frame) const;

private:
  Scene scene_;
  std::vector<std::vector<PersonState>> states_;
  std::vector<Clothing> clothing_;
  cv::Mat3f background_;
  Degrader degrader_;
};

} // namespace locomotion
