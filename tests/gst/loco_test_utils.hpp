// SPDX-License-Identifier: LGPL-2.1-or-later
// Helpers for element tests: frames from OpenCV images, masks out of metas, overlap scores.
#pragma once

#include <gst/check/gstharness.h>
#include <gst/locomotion/locomotion.h>
#include <gst/video/video.h>
#include <opencv2/core.hpp>

#include <locomotion/track_metrics.hpp>

#include <string>
#include <vector>

namespace loco_test
{

// A BGR or BGRx video buffer (per info, with its strides) holding a BGR image; pts = i / fps.
GstBuffer *buffer_from_bgr(const cv::Mat &bgr, const GstVideoInfo &info, int index);

// Caps string for raw video of this format and size at 10 fps.
std::string caps_string(const char *format, int width, int height);

// The meta's mask resampled to its frame size (255 foreground, 127 shadow, 0 background).
cv::Mat mask_at_frame_size(const GstLocoMaskMeta *meta);

// Intersection over union of mask == 255 and a rectangle.
double iou(const cv::Mat &mask, const cv::Rect &truth);

// A textured static background (gradients + fixed noise).
cv::Mat make_background(cv::Size size, unsigned seed = 1);

// The background with sensor noise and, where box is non-empty, a cyan square drawn on it
// (distinct from the background in colour and in luma, so gray formats see it too).
cv::Mat frame_with_square(const cv::Mat &background, const cv::Rect &box, unsigned seed);

// Frame i of the standard moving-square scene: static for `still` frames, then a 24×24 square
// moving right by 2 px a frame; square receives its box (empty before it appears).
cv::Mat moving_square_frame(const cv::Mat &background, int i, int still, cv::Rect &square);

// What the chain reported for one frame.
struct ChainFrame {
  std::vector<GstLocoTrack> tracks;
  int flow_fields = 0, flow_valid = 0; // flow meta: fields, measured samples
};

// Runs `filesrc ! decodebin ! videoconvert ! bgsub BGSUB_EXTRA ! humantrack camera=CAMERA EXTRA !
// motionflow ! appsink` over a video file; every frame's metas, in order. A pipeline error is
// returned in *error (empty when none).
std::vector<ChainFrame> run_tracking_chain(const std::string &video, const std::string &camera,
                                           const std::string &humantrack_extra, std::string &error,
                                           const std::string &bgsub_extra = "");

// The confirmed tracks of a frame, for scoring: the people measured in it, as the decoder's JSON
// reports them (tentative ones are not yet people; a lost one is a prediction, not a person seen).
std::vector<locomotion::ObservedTrack> observed_tracks(const ChainFrame &frame);

// The first error posted on a pipeline's bus, "message: debug", popped; "" when there is none.
std::string take_pipeline_error(GstElement *pipeline);

// The text of an error or warning message: "message | debug".
std::string message_text(GstMessage *m);

// Track 7 in frame i (25 fps) as humantrack leaves it: one person walking along +X at 1.4 m/s, 8 m
// in front of the default camera, confirmed, in a 320 x 240 frame.
GstLocoTrack walker_track(int i);

} // namespace loco_test
