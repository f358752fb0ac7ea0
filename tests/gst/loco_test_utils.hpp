// Helpers for element tests: frames from OpenCV images, masks out of metas, overlap scores.
#pragma once

#include <gst/check/gstharness.h>
#include <gst/locomotion/locomotion.h>
#include <gst/video/video.h>
#include <opencv2/core.hpp>

#include <string>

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

} // namespace loco_test
