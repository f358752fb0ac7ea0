// SPDX-License-Identifier: LGPL-2.1-or-later
// Writing a rendered scene to disk: MJPEG video, camera file, ground truth, masks.
#pragma once

#include "locomotion/synth_scene.hpp"

#include <string>
#include <vector>

namespace locomotion
{

// What to write besides the video, camera file and ground truth.
struct RenderOptions {
  bool masks = false;          // OUTDIR/masks/NNNNNN.png: track id per pixel, 0 background
  std::vector<int> png_frames; // OUTDIR/frame-NNNNNN.png for these frames
};

// What was written, and how long it took.
struct RenderReport {
  int frames = 0;
  double seconds = 0; // wall-clock time of simulating, rendering and writing
  std::string video, camera, truth;
};

// Renders the scene into outdir (created if missing): video.avi (MJPEG in AVI, OpenCV's own
// writer, at the scene's JPEG quality), camera.yml (full form) and truth.jsonl (one line per
// frame). Throws std::runtime_error naming the file that cannot be written.
RenderReport render_scene(const Scene &scene, const std::string &outdir,
                          const RenderOptions &options = {});

} // namespace locomotion
