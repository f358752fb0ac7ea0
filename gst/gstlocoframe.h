/* gst-locomotion: video frames as OpenCV images, honouring plane strides.
 * Copyright (C) 2026 gst-locomotion developers
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#pragma once

#include <gst/video/video.h>
#include <opencv2/core.hpp>

/* The raw formats every locomotion element accepts, for caps strings. */
#define LOCO_VIDEO_FORMATS "{ I420, YV12, NV12, GRAY8, BGR, RGB, BGRx, BGRA, RGBx, RGBA }"

/* A header over plane `plane` of a mapped frame, with the frame's own stride (no copy). */
cv::Mat loco_frame_plane (GstVideoFrame *frame, guint plane);

/* Turns mapped frames of any LOCO_VIDEO_FORMATS into BGR (or gray) images of a given size.
 * Keeps its scratch images between frames so that a stream of one size allocates once. */
class LocoFrameConverter
{
public:
  /* The frame as an 8-bit image of `size`: 3-channel BGR, or 1-channel for GRAY8 input. The
   * result may be a header on the frame itself (BGR or GRAY8 at full size): read it before
   * writing to the frame. */
  const cv::Mat &to_bgr (GstVideoFrame *frame, cv::Size size);

  /* The frame's luma (or gray) as an 8-bit image of `size`. */
  const cv::Mat &to_gray (GstVideoFrame *frame, cv::Size size);

private:
  cv::Mat out_, resized_, planes_[3], uv_, merged_;
};

/* Writes a gray image (of any size: resized with nearest neighbour) over the whole frame as a
 * gray picture, in the frame's own format. scratch keeps the resized copy between frames. */
void loco_frame_fill_gray (GstVideoFrame *frame, const cv::Mat &gray, cv::Mat &scratch);
