// SPDX-License-Identifier: LGPL-2.1-or-later
// Backgrounds of the scene generator: an image file or a procedural textured ground.
#pragma once

#include "locomotion/camera.hpp"
#include "locomotion/synth_scene.hpp"

#include <opencv2/core.hpp>

#include <cstdint>

namespace locomotion
{

// Paving seen through the camera: tiles of tile_m with grout lines, per-tile shade, two scales of
// noise and a darker border band every 8 tiles on the ground; sky and a skyline of buildings above
// the horizon. Detail finer than a pixel fades to its mean instead of aliasing. RGB, 0-255.
cv::Mat3f procedural_background(const Camera &camera, double tile_m, std::uint64_t seed);

// The scene's background (RGB, 0-255, the camera's image size): its image file scaled to the
// frame, or the procedural ground. Throws std::runtime_error naming an unreadable image.
cv::Mat3f scene_background(const Scene &scene);

} // namespace locomotion
