#include "loco_test_utils.hpp"
#include "../common/test_images.hpp"

#include <opencv2/imgproc.hpp>

#include <random>
#include <stdexcept>

namespace loco_test
{

GstBuffer *buffer_from_bgr(const cv::Mat &bgr, const GstVideoInfo &info, int index)
{
  GstBuffer *buf = gst_buffer_new_allocate(nullptr, GST_VIDEO_INFO_SIZE(&info), nullptr);
  GstVideoFrame frame;
  if (!gst_video_frame_map(&frame, &info, buf, GST_MAP_WRITE))
    throw std::runtime_error("cannot map test frame");
  cv::Mat plane(GST_VIDEO_INFO_HEIGHT(&info), GST_VIDEO_INFO_WIDTH(&info),
                CV_8UC(GST_VIDEO_FRAME_COMP_PSTRIDE(&frame, 0)),
                GST_VIDEO_FRAME_PLANE_DATA(&frame, 0), GST_VIDEO_FRAME_PLANE_STRIDE(&frame, 0));
  if (plane.channels() == 3)
    bgr.copyTo(plane);
  else
    cv::cvtColor(bgr, plane, cv::COLOR_BGR2BGRA);
  gst_video_frame_unmap(&frame);
  const int fps_n = GST_VIDEO_INFO_FPS_N(&info) > 0 ? GST_VIDEO_INFO_FPS_N(&info) : 10;
  const int fps_d = GST_VIDEO_INFO_FPS_D(&info) > 0 ? GST_VIDEO_INFO_FPS_D(&info) : 1;
  GST_BUFFER_PTS(buf) = gst_util_uint64_scale(index, GST_SECOND * fps_d, fps_n);
  GST_BUFFER_DURATION(buf) = gst_util_uint64_scale(1, GST_SECOND * fps_d, fps_n);
  return buf;
}

std::string caps_string(const char *format, int width, int height)
{
  return std::string("video/x-raw,format=") + format + ",width=" + std::to_string(width) +
         ",height=" + std::to_string(height) + ",framerate=10/1";
}

cv::Mat mask_at_frame_size(const GstLocoMaskMeta *meta)
{
  GstMapInfo map;
  if (!gst_buffer_map(meta->mask, &map, GST_MAP_READ))
    throw std::runtime_error("cannot map mask");
  cv::Mat mask(meta->mask_height, meta->mask_width, CV_8UC1, map.data, meta->mask_stride);
  cv::Mat out;
  cv::resize(mask, out, cv::Size(meta->frame_width, meta->frame_height), 0, 0, cv::INTER_NEAREST);
  gst_buffer_unmap(meta->mask, &map);
  return out;
}

double iou(const cv::Mat &mask, const cv::Rect &r)
{
  return loco_test_images::mask_iou(mask, r);
}

cv::Mat make_background(cv::Size size, unsigned seed)
{
  return loco_test_images::make_background(size, seed);
}

cv::Mat frame_with_square(const cv::Mat &background, const cv::Rect &box, unsigned seed)
{
  cv::Mat frame = background.clone();
  if (box.area() > 0)
    frame(box & cv::Rect(0, 0, frame.cols, frame.rows)).setTo(cv::Scalar(230, 240, 60));
  cv::Mat noise(frame.size(), CV_16SC3);
  cv::theRNG().state = seed;
  cv::randn(noise, 0, 2.0);
  cv::Mat f16;
  frame.convertTo(f16, CV_16SC3);
  f16 += noise;
  f16.convertTo(frame, CV_8UC3);
  return frame;
}

cv::Mat moving_square_frame(const cv::Mat &background, int i, int still, cv::Rect &square)
{
  square = i >= still ? cv::Rect(10 + 2 * (i - still), background.rows / 3, 24, 24) : cv::Rect();
  return frame_with_square(background, square, 1000u + unsigned(i));
}

} // namespace loco_test
