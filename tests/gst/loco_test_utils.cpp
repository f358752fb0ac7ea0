// SPDX-License-Identifier: LGPL-2.1-or-later
#include "loco_test_utils.hpp"
#include "../common/test_images.hpp"

#include <gst/app/gstappsink.h>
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

std::vector<ChainFrame> run_tracking_chain(const std::string &video, const std::string &camera,
                                           const std::string &humantrack_extra, std::string &error,
                                           const std::string &bgsub_extra)
{
  error.clear();
  const std::string launch = "filesrc location=\"" + video +
                             "\" ! decodebin ! videoconvert ! bgsub " + bgsub_extra +
                             " ! humantrack camera=\"" + camera + "\" " + humantrack_extra +
                             " ! motionflow ! appsink name=sink sync=false";
  GError *err = nullptr;
  GstElement *pipe = gst_parse_launch(launch.c_str(), &err);
  std::vector<ChainFrame> out;
  if (!pipe || err) {
    error = err ? err->message : "cannot build the pipeline";
    if (err)
      g_error_free(err);
    if (pipe)
      gst_object_unref(pipe);
    return out;
  }
  GstElement *sink = gst_bin_get_by_name(GST_BIN(pipe), "sink");
  gst_element_set_state(pipe, GST_STATE_PLAYING);
  while (GstSample *sample = gst_app_sink_pull_sample(GST_APP_SINK(sink))) {
    GstBuffer *b = gst_sample_get_buffer(sample);
    ChainFrame o;
    if (GstLocoTrackMeta *tm = gst_buffer_get_loco_track_meta(b))
      o.tracks.assign(tm->tracks, tm->tracks + tm->n_tracks);
    if (GstLocoFlowMeta *fm = gst_buffer_get_loco_flow_meta(b)) {
      o.flow_fields = int(fm->n_fields);
      GstMapInfo map;
      if (fm->data && gst_buffer_map(fm->data, &map, GST_MAP_READ)) {
        for (guint i = 0; i < fm->n_fields; ++i) {
          const GstLocoFlowField &f = fm->fields[i];
          for (guint r = 0; r < f.rows; ++r)
            for (guint c = 0; c < f.cols; ++c) {
              gboolean valid = FALSE;
              gst_loco_flow_meta_get_vector_mapped(fm, &map, i, c, r, nullptr, nullptr, &valid);
              o.flow_valid += valid ? 1 : 0;
            }
        }
        gst_buffer_unmap(fm->data, &map);
      }
    }
    out.push_back(std::move(o));
    gst_sample_unref(sample);
  }
  error = take_pipeline_error(pipe);
  gst_element_set_state(pipe, GST_STATE_NULL);
  gst_object_unref(sink);
  gst_object_unref(pipe);
  return out;
}

std::string take_pipeline_error(GstElement *pipeline)
{
  std::string error;
  GstBus *bus = gst_element_get_bus(pipeline);
  if (GstMessage *m = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR)) {
    GError *e = nullptr;
    gchar *dbg = nullptr;
    gst_message_parse_error(m, &e, &dbg);
    error = std::string(e->message) + ": " + (dbg ? dbg : "");
    g_error_free(e);
    g_free(dbg);
    gst_message_unref(m);
  }
  gst_object_unref(bus);
  return error;
}

GstLocoTrack walker_track(int i)
{
  GstLocoTrack t{};
  t.tracking_id = 7;
  t.status = GST_LOCO_TRACK_CONFIRMED;
  t.x = 100 + i;
  t.y = 60;
  t.w = 30;
  t.h = 90;
  t.foot_x = t.x + 15;
  t.foot_y = 150;
  t.head_x = t.foot_x;
  t.head_y = 60;
  t.ground_x = -1.0f + 1.4f * i / 25;
  t.ground_y = 8;
  t.height = 1.75f;
  t.vx = 1.4f;
  t.speed = 1.4f;
  t.confidence = 1;
  return t;
}

std::string message_text(GstMessage *m)
{
  GError *err = nullptr;
  gchar *debug = nullptr;
  if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR)
    gst_message_parse_error(m, &err, &debug);
  else
    gst_message_parse_warning(m, &err, &debug);
  std::string s = std::string(err ? err->message : "") + " | " + (debug ? debug : "");
  g_clear_error(&err);
  g_free(debug);
  return s;
}

std::vector<locomotion::ObservedTrack> observed_tracks(const ChainFrame &frame)
{
  std::vector<locomotion::ObservedTrack> out;
  for (const GstLocoTrack &t : frame.tracks) {
    if (t.status != GST_LOCO_TRACK_CONFIRMED)
      continue;
    locomotion::ObservedTrack o;
    o.id = int(t.tracking_id);
    o.ground = {t.ground_x, t.ground_y};
    o.height = t.height;
    o.speed = t.speed;
    out.push_back(o);
  }
  return out;
}

} // namespace loco_test
