// SPDX-License-Identifier: LGPL-2.1-or-later
// A state-timeline picture like the paper's Fig. 3: per track, the decoded state 0-32 over frames
// on labelled bands W1-W16, R1-R16, S, with the true state underneath in grey.
#pragma once

#include "locomotion/synth_truth.hpp"

#include <opencv2/core.hpp>

#include <optional>
#include <vector>

namespace locomotion
{

// The largest picture drawn: px per side (PNG viewers and OpenCV's codecs stop near 2^15) and
// pixels in all (3 bytes each).
constexpr int kTimelineMaxSide = 32767;
constexpr long long kTimelineMaxPixels = 64LL * 1000 * 1000;

// What to draw and how big.
struct TimelineOptions {
  int width = 1400;              // px of the image
  int panel_height = 560;        // px per track panel
  std::optional<int> track;      // only this decoded track id (all tracks when empty)
  int longest = 0;               // > 0: only the tracks decoded in most frames, this many
  double match_distance_m = 1.0; // truth matched to the decoded track per frame by ground distance
};

// Where one track's panel put things, so callers (and tests) can find the curve.
struct TimelinePanel {
  int track_id = 0;
  cv::Rect plot; // the plotting area inside the image
  int first_frame = 0, last_frame = 0;
  // Column of a frame's centre and row of a state's band centre.
  int x_of(int frame) const;
  int y_of(int state) const;
};

// The picture and its panels, one per track in increasing id order, stacked top to bottom.
struct TimelinePlot {
  cv::Mat image; // CV_8UC3, BGR
  std::vector<TimelinePanel> panels;
};

// The colour (BGR) a track's curve is drawn in: saturated, never grey.
cv::Scalar timeline_track_colour(int track_id);

// The grey of the true state's line.
cv::Scalar truth_colour();

// Draws the decoded states of every track (or options.track); truth may be empty, else its
// frames pair with decoded's by position and the truth person matched to the track (by ground
// distance, same id on ties) is drawn underneath. Throws std::invalid_argument when decoded has no
// frames, no tracks, or not options.track (the message lists the ids present), when the sizes are
// too small to draw or the picture would be larger than kTimelineMaxSide per side or
// kTimelineMaxPixels in all, and when truth has another frame count.
TimelinePlot plot_timeline(const std::vector<TruthFrame> &decoded,
                           const std::vector<TruthFrame> &truth = {},
                           const TimelineOptions &options = {});

} // namespace locomotion
