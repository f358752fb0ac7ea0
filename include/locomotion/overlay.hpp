// SPDX-License-Identifier: LGPL-2.1-or-later
// Drawing tracked people on video frames: box and ID, mode and phase label, the decoded pose's
// skeleton (the paper's Fig. 4) and the measured flow, in a stable colour per track.
#pragma once

#include "locomotion/overlay_canvas.hpp"
#include "locomotion/skeleton.hpp"
#include "locomotion/states.hpp"

#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <string>

namespace locomotion
{

// One person of a frame as the overlay draws them (from the track and decoded-state metas).
struct OverlayPerson {
  int id = 0;
  bool has_box = false;
  cv::Rect2f box; // frame pixels
  bool has_state = false;
  Mode mode = Mode::Stand;
  int phase = 0;           // 0-15 within the mode
  int state = kStandState; // 0-32
  double confidence = 0;   // 0..1
  double cadence = 0;      // steps per minute; 0: unknown (not drawn)
  bool has_pose = false;
  std::array<cv::Point2f, kJointCount> joints2d{}; // frame pixels, Joint order
  std::array<cv::Point3f, kJointCount> joints3d{}; // world metres, Z up, Joint order
};

// Stroke and text sizes for one frame size, so drawings read the same at any resolution.
struct OverlayStyle {
  double line_width = 1;   // frame pixels
  int text_height = 9;     // cap height of label text, frame pixels
  double font_scale = 0.3; // cv::FONT_HERSHEY_SIMPLEX scale giving text_height
  int font_thickness = 1;
  int padding = 2; // around label text, frame pixels
};

// The style for frames `frame_height` pixels high; line_width 0 picks it from the height.
OverlayStyle overlay_style(int frame_height, double line_width = 0);

// The colour of a track: hue stepped by the golden ratio per id (stable, and far apart for
// consecutive ids), full saturation, bright.
Rgb track_colour(int id);

// Black or white, whichever reads better on `background`.
Rgb text_colour_on(const Rgb &background);

// The label of a person into out (reusing its storage): "3 walk W9 0.87", "3 run R2 0.50",
// "3 stand 0.95", or "3" without a decoded state. Phases print 1-based as in the paper.
void overlay_label(const OverlayPerson &person, std::string &out);

// Where a label of text_size (with baseline) goes for a box: above it, or just inside its top
// when there is no room above, moved so that it lies inside a frame of frame_size.
cv::Rect label_rect(const cv::Rect2f &box, cv::Size text_size, int baseline, cv::Size frame_size,
                    int padding);

// The box outline of a person (when it has one).
void draw_box(Canvas &canvas, const OverlayPerson &person, const OverlayStyle &style);

// The label of a person on a filled background in the track's colour; label is scratch text.
void draw_label(Canvas &canvas, const OverlayPerson &person, const OverlayStyle &style,
                std::string &label);

// The person's decoded pose as bones (skeleton_bones()) and joints in joints2d; bones with a
// non-finite or far off-frame end are skipped.
void draw_skeleton(Canvas &canvas, const OverlayPerson &person, const OverlayStyle &style);

// A view of one track's flow field: sample (c, r) sits at origin + (c·step.x, r·step.y) and
// moved by vectors[r·cols + c] × vector_scale since the previous frame where valid[...] != 0.
struct FlowGridView {
  int track_id = 0;
  cv::Point2f origin, step;
  int cols = 0, rows = 0;
  const cv::Point2f *vectors = nullptr;
  const std::uint8_t *valid = nullptr;
  cv::Point2f vector_scale{1, 1};
};

// Arrows of a flow field (four times their length, ending where the sample is now), about one
// every 8 pixels of a 480-line frame (subsampled from the grid), in the track's colour.
void draw_flow(Canvas &canvas, const FlowGridView &flow, const OverlayStyle &style);

} // namespace locomotion
