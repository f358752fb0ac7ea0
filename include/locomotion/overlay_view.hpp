// SPDX-License-Identifier: LGPL-2.1-or-later
// A novel-viewpoint inset: the recovered 3D poses on the ground plane seen from the side or
// from above (the paper's Fig. 5(b)), fitted to the people with a metre grid.
#pragma once

#include "locomotion/overlay.hpp"
#include "locomotion/overlay_canvas.hpp"

#include <opencv2/core.hpp>

#include <vector>

namespace locomotion
{

// Which way the inset looks: none, from the side (along +Y: world X to the right, Z up), or
// from above (world X to the right, Y up the inset).
enum class OverlayView { None, Side, Top };

// An orthographic projection of world points (metres) into an inset of the frame.
struct ViewProjection {
  OverlayView view = OverlayView::None;
  cv::Rect inset;                 // frame pixels
  cv::Point2d lo{0, 0}, hi{1, 1}; // extent shown, in the view's axes (metres)
  double scale = 1;               // pixels per metre
  cv::Point2d offset{0, 0};       // pixel position of `lo` within the inset (from bottom-left)

  // The view's two axes of a world point: (X, Z) from the side, (X, Y) from above.
  cv::Point2d axes(const cv::Point3f &world) const;
  // Frame pixel of a world point.
  cv::Point2f project(const cv::Point3f &world) const;
};

// The inset's place: the top-right corner, a third of the frame wide and high.
cv::Rect view_inset_rect(cv::Size frame);

// Fits the people's poses (with a margin, whole metres, at least 2 m each way, the ground
// always in the side view) into the inset at one scale for both axes, centred.
ViewProjection fit_view(OverlayView view, const std::vector<OverlayPerson> &people,
                        const cv::Rect &inset, double margin_m = 0.5);

// Draws the inset: dark background, border, metre grid (the ground line brighter in the side
// view) and each person's 3D skeleton in their track colour.
void draw_view(Canvas &canvas, const ViewProjection &projection,
               const std::vector<OverlayPerson> &people, const OverlayStyle &style);

} // namespace locomotion
