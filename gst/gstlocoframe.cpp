/* gst-locomotion: video frames as OpenCV images, honouring plane strides.
 * Copyright (C) 2026 gst-locomotion developers
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#include "gstlocoframe.h"

#include <opencv2/imgproc.hpp>

#include <stdexcept>
#include <string>

cv::Mat
loco_frame_plane (GstVideoFrame *frame, guint plane)
{
  const GstVideoFormatInfo *finfo = frame->info.finfo;
  /* The plane's first component tells its size and how many bytes a pixel takes. */
  guint comp = 0;
  for (guint c = 0; c < GST_VIDEO_FORMAT_INFO_N_COMPONENTS (finfo); c++)
    if (GST_VIDEO_FORMAT_INFO_PLANE (finfo, c) == plane) {
      comp = c;
      break;
    }
  const int w = GST_VIDEO_FRAME_COMP_WIDTH (frame, comp);
  const int h = GST_VIDEO_FRAME_COMP_HEIGHT (frame, comp);
  const int pstride = GST_VIDEO_FRAME_COMP_PSTRIDE (frame, comp);
  /* Packed RGB formats: the pixel stride covers every channel of the plane. */
  int channels = pstride > 0 ? pstride : 1;
  return cv::Mat (h, w, CV_8UC (channels), GST_VIDEO_FRAME_PLANE_DATA (frame, plane),
      GST_VIDEO_FRAME_PLANE_STRIDE (frame, plane));
}

/* A scratch image may be left as a header on an earlier (now unmapped) frame; OpenCV would
 * write through it when the size matches. Headers own no UMatData: drop them. */
static void
drop_alias (cv::Mat &m)
{
  if (m.data && !m.u)
    m.release ();
}

static void
resize_into (const cv::Mat &src, cv::Size size, cv::Mat &dst, int interpolation)
{
  if (src.size () == size) {
    dst = src;
    return;
  }
  drop_alias (dst);
  cv::resize (src, dst, size, 0, 0, interpolation);
}

/* Converts into a header on frame memory; fails loudly rather than write elsewhere. */
static void
convert_into_frame (const cv::Mat &src, cv::Mat &plane, int code)
{
  uchar *data = plane.data;
  cv::cvtColor (src, plane, code);
  CV_Assert (plane.data == data);
}

const cv::Mat &
LocoFrameConverter::to_bgr (GstVideoFrame *frame, cv::Size size)
{
  const GstVideoFormat fmt = GST_VIDEO_FRAME_FORMAT (frame);
  drop_alias (out_);
  drop_alias (resized_);
  drop_alias (planes_[0]);
  switch (fmt) {
    case GST_VIDEO_FORMAT_GRAY8:
    case GST_VIDEO_FORMAT_BGR:
      resize_into (loco_frame_plane (frame, 0), size, out_, cv::INTER_AREA);
      return out_;
    case GST_VIDEO_FORMAT_RGB:
    case GST_VIDEO_FORMAT_BGRx:
    case GST_VIDEO_FORMAT_BGRA:
    case GST_VIDEO_FORMAT_RGBx:
    case GST_VIDEO_FORMAT_RGBA: {
      resize_into (loco_frame_plane (frame, 0), size, resized_, cv::INTER_AREA);
      const int code = fmt == GST_VIDEO_FORMAT_RGB ? cv::COLOR_RGB2BGR
                       : (fmt == GST_VIDEO_FORMAT_BGRx || fmt == GST_VIDEO_FORMAT_BGRA)
                           ? cv::COLOR_BGRA2BGR
                           : cv::COLOR_RGBA2BGR;
      cv::cvtColor (resized_, out_, code);
      return out_;
    }
    case GST_VIDEO_FORMAT_I420:
    case GST_VIDEO_FORMAT_YV12:
    case GST_VIDEO_FORMAT_NV12: {
      /* Chroma is upsampled to the target size and converted per pixel: the planes keep their
       * own strides, which cvtColor's planar codes cannot take. */
      resize_into (loco_frame_plane (frame, 0), size, planes_[0], cv::INTER_AREA);
      if (fmt == GST_VIDEO_FORMAT_NV12) {
        cv::resize (loco_frame_plane (frame, 1), uv_, size, 0, 0, cv::INTER_LINEAR);
        cv::Mat uv[2] = { planes_[1], planes_[2] };
        cv::split (uv_, uv);
        planes_[1] = uv[0];
        planes_[2] = uv[1];
      } else {
        const guint u = GST_VIDEO_FORMAT_INFO_PLANE (frame->info.finfo, 1);
        const guint v = GST_VIDEO_FORMAT_INFO_PLANE (frame->info.finfo, 2);
        cv::resize (loco_frame_plane (frame, u), planes_[1], size, 0, 0, cv::INTER_LINEAR);
        cv::resize (loco_frame_plane (frame, v), planes_[2], size, 0, 0, cv::INTER_LINEAR);
      }
      cv::merge (planes_, 3, merged_);
      cv::cvtColor (merged_, out_, cv::COLOR_YUV2BGR);
      return out_;
    }
    default:
      throw std::invalid_argument (std::string ("unsupported video format ") +
                                   gst_video_format_to_string (fmt) +
                                   ": put videoconvert before this element");
  }
}

const cv::Mat &
LocoFrameConverter::to_gray (GstVideoFrame *frame, cv::Size size)
{
  const GstVideoFormat fmt = GST_VIDEO_FRAME_FORMAT (frame);
  drop_alias (out_);
  drop_alias (resized_);
  switch (fmt) {
    case GST_VIDEO_FORMAT_GRAY8:
    case GST_VIDEO_FORMAT_I420:
    case GST_VIDEO_FORMAT_YV12:
    case GST_VIDEO_FORMAT_NV12:
      resize_into (loco_frame_plane (frame, 0), size, out_, cv::INTER_AREA);
      return out_;
    case GST_VIDEO_FORMAT_BGR:
    case GST_VIDEO_FORMAT_RGB:
    case GST_VIDEO_FORMAT_BGRx:
    case GST_VIDEO_FORMAT_BGRA:
    case GST_VIDEO_FORMAT_RGBx:
    case GST_VIDEO_FORMAT_RGBA: {
      resize_into (loco_frame_plane (frame, 0), size, resized_, cv::INTER_AREA);
      const bool rgb_order = fmt == GST_VIDEO_FORMAT_RGB || fmt == GST_VIDEO_FORMAT_RGBx ||
                             fmt == GST_VIDEO_FORMAT_RGBA;
      const int code = resized_.channels () == 3
                           ? (rgb_order ? cv::COLOR_RGB2GRAY : cv::COLOR_BGR2GRAY)
                           : (rgb_order ? cv::COLOR_RGBA2GRAY : cv::COLOR_BGRA2GRAY);
      cv::cvtColor (resized_, out_, code);
      return out_;
    }
    default:
      throw std::invalid_argument (std::string ("unsupported video format ") +
                                   gst_video_format_to_string (fmt) +
                                   ": put videoconvert before this element");
  }
}

void
loco_frame_fill_gray (GstVideoFrame *frame, const cv::Mat &gray, cv::Mat &scratch)
{
  const cv::Size size (GST_VIDEO_FRAME_WIDTH (frame), GST_VIDEO_FRAME_HEIGHT (frame));
  drop_alias (scratch);
  resize_into (gray, size, scratch, cv::INTER_NEAREST);
  const GstVideoFormat fmt = GST_VIDEO_FRAME_FORMAT (frame);
  cv::Mat plane0 = loco_frame_plane (frame, 0);
  switch (fmt) {
    case GST_VIDEO_FORMAT_GRAY8:
      scratch.copyTo (plane0);
      break;
    case GST_VIDEO_FORMAT_I420:
    case GST_VIDEO_FORMAT_YV12:
    case GST_VIDEO_FORMAT_NV12:
      scratch.copyTo (plane0);
      for (guint p = 1; p < GST_VIDEO_FRAME_N_PLANES (frame); p++) {
        cv::Mat chroma = loco_frame_plane (frame, p);
        chroma.setTo (cv::Scalar::all (128));
      }
      break;
    case GST_VIDEO_FORMAT_BGR:
    case GST_VIDEO_FORMAT_RGB:
      convert_into_frame (scratch, plane0, cv::COLOR_GRAY2BGR);
      break;
    case GST_VIDEO_FORMAT_BGRx:
    case GST_VIDEO_FORMAT_BGRA:
    case GST_VIDEO_FORMAT_RGBx:
    case GST_VIDEO_FORMAT_RGBA:
      convert_into_frame (scratch, plane0, cv::COLOR_GRAY2BGRA);
      break;
    default:
      throw std::invalid_argument (
          std::string ("unsupported video format ") + gst_video_format_to_string (fmt));
  }
}
