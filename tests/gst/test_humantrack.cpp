// SPDX-License-Identifier: LGPL-2.1-or-later
// humantrack in GstHarness: a person of known height and speed drawn into mask metas through a
// known camera.
#include "loco_test_utils.hpp"

#include <gst/check/gstharness.h>
#include <gst/locomotion/locomotion.h>
#include <gtest/gtest.h>
#include <locomotion/camera.hpp>
#include <locomotion/person_detector.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

using namespace loco_test;

namespace
{

constexpr int kW = 640, kH = 480;

std::string default_camera()
{
  const char *src = std::getenv("LOCOMOTION_SOURCE_DIR");
  return std::string(src ? src : ".") + "/examples/cameras/default.yml";
}

// A frame whose mask holds one upright person, 1.75 m tall and 0.5 m wide, standing at ground
// (gx, gy) as the camera sees them; pts = index × pts_step. The mask has mask_scale of the
// frame's size (as bgsub's scale makes it); the blob is in frame pixels.
GstBuffer *person_frame(const locomotion::Camera &cam, double gx, double gy, int index,
                        GstClockTime pts_step, bool with_mask = true, double mask_scale = 1.0)
{
  GstBuffer *buf = gst_buffer_new_allocate(nullptr, kW * kH * 4, nullptr);
  GST_BUFFER_PTS(buf) = index * pts_step;
  GST_BUFFER_DURATION(buf) = pts_step;
  if (!with_mask)
    return buf;
  const cv::Point2d foot = cam.project({gx, gy, 0}), head = cam.project({gx, gy, 1.75});
  const cv::Point2d left = cam.project({gx - 0.25, gy, 0}), right = cam.project({gx + 0.25, gy, 0});
  const cv::Rect box(cv::Point(int(std::lround(left.x)), int(std::lround(head.y))),
                     cv::Point(int(std::lround(right.x)), int(std::lround(foot.y))));
  const int mw = int(std::lround(kW * mask_scale)), mh = int(std::lround(kH * mask_scale));
  GstBuffer *mask = gst_buffer_new_allocate(nullptr, gsize(mw) * mh, nullptr);
  GstMapInfo map;
  gst_buffer_map(mask, &map, GST_MAP_WRITE);
  cv::Mat m(mh, mw, CV_8UC1, map.data);
  m.setTo(0);
  // An ellipse-ish silhouette: full box minus the corners, as a person's mask is.
  const float sx = float(mw) / kW, sy = float(mh) / kH;
  cv::ellipse(m,
              cv::RotatedRect(
                  cv::Point2f((box.x + box.width / 2.0f) * sx, (box.y + box.height / 2.0f) * sy),
                  cv::Size2f(box.width * sx, box.height * sy), 0),
              cv::Scalar(255), cv::FILLED);
  const int area = int(std::lround(cv::countNonZero(m) / (sx * sy)));
  gst_buffer_unmap(mask, &map);
  GstLocoMaskMeta *mm = gst_buffer_add_loco_mask_meta(buf, mask, mw, mh, mw, kW, kH);
  GstLocoBlob blob = {box.x,
                      box.y,
                      box.width,
                      box.height,
                      guint(area),
                      float(box.x + box.width / 2.0),
                      float(box.y + box.height / 2.0)};
  gst_loco_mask_meta_set_blobs(mm, &blob, 1);
  gst_buffer_unref(mask);
  return buf;
}

// A frame whose mask holds nobody.
GstBuffer *empty_frame(int index, GstClockTime pts_step)
{
  GstBuffer *buf = gst_buffer_new_allocate(nullptr, kW * kH * 4, nullptr);
  GST_BUFFER_PTS(buf) = index * pts_step;
  GST_BUFFER_DURATION(buf) = pts_step;
  GstBuffer *mask = gst_buffer_new_allocate(nullptr, gsize(kW) * kH, nullptr);
  gst_buffer_memset(mask, 0, 0, gsize(kW) * kH);
  gst_buffer_add_loco_mask_meta(buf, mask, kW, kH, kW, kW, kH);
  gst_buffer_unref(mask);
  return buf;
}

struct PipelineRun {
  GstHarness *h;
  GstBus *bus;
  explicit PipelineRun(const std::string &launch)
      : h(gst_harness_new_parse(launch.c_str())), bus(gst_bus_new())
  {
    gst_element_set_bus(h->element, bus);
    gst_harness_set_src_caps_str(h, "video/x-raw,format=BGRx,width=640,height=480,framerate=10/1");
  }
  ~PipelineRun()
  {
    gst_element_set_bus(h->element, nullptr);
    gst_object_unref(bus);
    gst_harness_teardown(h);
  }
  int count_messages(const char *name)
  {
    int n = 0;
    while (GstMessage *m = gst_bus_pop_filtered(bus, GST_MESSAGE_ELEMENT)) {
      if (gst_structure_has_name(gst_message_get_structure(m), name))
        ++n;
      gst_message_unref(m);
    }
    return n;
  }
};

// Walks one person along +X at `speed` m/s as captured at capture_fps, with buffers stamped at
// 10 fps, their masks at mask_scale(i) of the frame size; returns the last track meta's track
// (asserting there is exactly one confirmed).
GstLocoTrack walk(
    PipelineRun &run, double speed, double capture_fps, int frames,
    const std::function<double(int)> &mask_scale = [](int) { return 1.0; })
{
  const locomotion::Camera cam = locomotion::Camera::load(default_camera());
  GstLocoTrack last{};
  for (int i = 0; i < frames; ++i) {
    const double x = -1.5 + speed * i / capture_fps;
    GstBuffer *out = gst_harness_push_and_pull(
        run.h, person_frame(cam, x, 9.0, i, GST_SECOND / 10, true, mask_scale(i)));
    EXPECT_NE(out, nullptr);
    if (!out)
      return last;
    GstLocoTrackMeta *tm = gst_buffer_get_loco_track_meta(out);
    EXPECT_NE(tm, nullptr);
    if (tm && tm->n_tracks == 1)
      last = tm->tracks[0];
    gst_buffer_unref(out);
  }
  return last;
}

// The bus's first error message text and details ("" when none).
std::string first_error(GstBus *bus)
{
  GstMessage *m = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR);
  if (!m)
    return "";
  GError *err = nullptr;
  gchar *dbg = nullptr;
  gst_message_parse_error(m, &err, &dbg);
  std::string text = std::string(err->message) + " | " + (dbg ? dbg : "");
  g_error_free(err);
  g_free(dbg);
  gst_message_unref(m);
  return text;
}

} // namespace

TEST(HumanTrack, WalkingPersonGetsOneConfirmedTrack)
{
  PipelineRun run("humantrack camera=" + default_camera());
  const GstLocoTrack t = walk(run, 1.3, 10, 40);
  EXPECT_EQ(t.status, GST_LOCO_TRACK_CONFIRMED);
  EXPECT_NEAR(t.speed, 1.3, 0.15);
  EXPECT_NEAR(t.heading, 0.0, 0.15);
  EXPECT_NEAR(t.height, 1.75, 0.1);
  EXPECT_NEAR(t.ground_y, 9.0, 0.3);
  EXPECT_NEAR(t.ground_x, -1.5 + 1.3 * 39 / 10.0, 0.3);
  // The box is in frame pixels around the person.
  EXPECT_GT(t.h, 50);
  EXPECT_GT(t.foot_y, t.head_y);
  EXPECT_EQ(run.count_messages("track-started"), 1);
}

// bgsub scale=0.5 or 0.25 makes masks of half or a quarter of the frame's size: the person is
// tracked as from a full-size mask (issue 17: it was "mask ... does not cover the camera's
// image" on the first frame).
TEST(HumanTrack, CoarseMasksAreTrackedAsFullSizeOnes)
{
  for (double scale : {0.5, 0.25}) {
    SCOPED_TRACE("mask scale " + std::to_string(scale));
    PipelineRun run("humantrack camera=" + default_camera());
    const GstLocoTrack t = walk(run, 1.3, 10, 40, [scale](int) { return scale; });
    EXPECT_EQ(t.status, GST_LOCO_TRACK_CONFIRMED);
    EXPECT_NEAR(t.speed, 1.3, 0.15);
    EXPECT_NEAR(t.height, 1.75, 0.15);
    EXPECT_NEAR(t.ground_y, 9.0, 0.3);
    EXPECT_NEAR(t.ground_x, -1.5 + 1.3 * 39 / 10.0, 0.3);
    EXPECT_EQ(run.count_messages("track-started"), 1);
    EXPECT_EQ(first_error(run.bus), "");
  }
}

// bgsub's scale changed in PLAYING: the masks change size mid-stream and the same track goes on.
TEST(HumanTrack, MaskScaleChangingMidStreamKeepsTheTrack)
{
  PipelineRun run("humantrack camera=" + default_camera());
  const GstLocoTrack t = walk(run, 1.3, 10, 40, [](int i) {
    return i < 15 ? 1.0 : i < 30 ? 0.5 : 0.33;
  });
  EXPECT_EQ(t.status, GST_LOCO_TRACK_CONFIRMED);
  EXPECT_NEAR(t.speed, 1.3, 0.15);
  EXPECT_NEAR(t.ground_x, -1.5 + 1.3 * 39 / 10.0, 0.3);
  EXPECT_EQ(run.count_messages("track-started"), 1) << "one track throughout";
  EXPECT_EQ(first_error(run.bus), "");
}

TEST(HumanTrack, StatedFrameRateOverridesTheTimestamps)
{
  // Captured at 7 fps, stamped at 10 fps (as vtest.avi): speeds come out 10/7 too high unless
  // the true rate is given.
  {
    PipelineRun naive("humantrack camera=" + default_camera());
    const GstLocoTrack t = walk(naive, 1.2, 7, 40);
    EXPECT_NEAR(t.speed, 1.2 * 10 / 7, 0.15);
  }
  PipelineRun told("humantrack framerate=7/1 camera=" + default_camera());
  const GstLocoTrack t = walk(told, 1.2, 7, 40);
  EXPECT_NEAR(t.speed, 1.2, 0.15);
}

// Frames that never came (every third one from frame 12 on, as a live source that falls behind
// or QoS drops them): the capture time at the stated rate skips them, so the speed stays the
// person's. Counted one frame period per buffer, it would come out about 1.4 times too high.
TEST(HumanTrack, FramesMissingFromTheStreamKeepTheCaptureTime)
{
  PipelineRun told("humantrack framerate=7/1 camera=" + default_camera());
  const locomotion::Camera cam = locomotion::Camera::load(default_camera());
  GstLocoTrack last{};
  for (int i = 0; i < 33; ++i) { // at frame 34 the person reaches the image's border
    if (i >= 12 && i % 3 == 0)
      continue;
    GstBuffer *out = gst_harness_push_and_pull(
        told.h, person_frame(cam, -1.5 + 1.2 * i / 7, 9.0, i, GST_SECOND / 10));
    ASSERT_NE(out, nullptr);
    GstLocoTrackMeta *tm = gst_buffer_get_loco_track_meta(out);
    ASSERT_NE(tm, nullptr);
    if (tm->n_tracks == 1)
      last = tm->tracks[0];
    gst_buffer_unref(out);
  }
  EXPECT_EQ(last.status, GST_LOCO_TRACK_CONFIRMED);
  EXPECT_NEAR(last.speed, 1.2, 0.15);
}

TEST(HumanTrack, ALostTrackEndsAfterDropTimeOfCaptureTime)
{
  // One person walks for 20 frames, then the masks are empty. drop-time is in capture time:
  // at framerate=10/1 one second is 10 frames, at 5/1 it is 5, however the buffers are stamped.
  for (const int fps : {10, 5}) {
    SCOPED_TRACE(fps);
    PipelineRun run("humantrack drop-time=1.0 framerate=" + std::to_string(fps) +
                    "/1 camera=" + default_camera());
    GstElement *track = gst_harness_find_element(run.h, "humantrack");
    double drop_time = 0;
    g_object_get(track, "drop-time", &drop_time, nullptr);
    gst_object_unref(track);
    EXPECT_DOUBLE_EQ(drop_time, 1.0);
    walk(run, 1.0, fps, 20);
    ASSERT_EQ(run.count_messages("track-started"), 1);
    int ended_after = -1;
    for (int i = 0; i < 40 && ended_after < 0; ++i) {
      GstBuffer *out = gst_harness_push_and_pull(run.h, empty_frame(20 + i, GST_SECOND / 10));
      ASSERT_NE(out, nullptr);
      gst_buffer_unref(out);
      if (run.count_messages("track-ended") > 0)
        ended_after = i + 1;
    }
    // Lost from the first empty frame; removed once a second has passed since.
    EXPECT_EQ(ended_after, fps + 1);
  }
}

TEST(HumanTrack, HoldRegionsGoUpstream)
{
  PipelineRun run("humantrack camera=" + default_camera());
  const GstLocoTrack t = walk(run, 1.0, 10, 20);
  ASSERT_EQ(t.status, GST_LOCO_TRACK_CONFIRMED);
  bool found = false;
  int x = 0, w = 0;
  // One event per frame: the last one holds the person where the last meta put them.
  while (GstEvent *e = gst_harness_try_pull_upstream_event(run.h)) {
    const GstStructure *s = gst_event_get_structure(e);
    if (GST_EVENT_TYPE(e) == GST_EVENT_CUSTOM_UPSTREAM && s &&
        gst_structure_has_name(s, "locomotion-hold-regions")) {
      const GValue *rects = gst_structure_get_value(s, "rects");
      found = gst_value_array_get_size(rects) == 4;
      if (found) {
        x = g_value_get_int(gst_value_array_get_value(rects, 0));
        w = g_value_get_int(gst_value_array_get_value(rects, 2));
      }
    }
    gst_event_unref(e);
  }
  // The held box covers the person.
  EXPECT_LE(x, t.x + 1);
  EXPECT_GE(x + w, t.x + t.w - 1);
  EXPECT_TRUE(found);
}

TEST(HumanTrack, PersonHeightsGoUpstreamOnceForTheCamera)
{
  PipelineRun run("humantrack min-height=1.6 camera=" + default_camera());
  walk(run, 1.0, 10, 5);
  const locomotion::Camera cam = locomotion::Camera::load(default_camera());
  int events = 0;
  std::vector<double> heights;
  while (GstEvent *e = gst_harness_try_pull_upstream_event(run.h)) {
    const GstStructure *s = gst_event_get_structure(e);
    if (GST_EVENT_TYPE(e) == GST_EVENT_CUSTOM_UPSTREAM && s &&
        gst_structure_has_name(s, "locomotion-person-heights")) {
      ++events;
      const GValue *list = gst_structure_get_value(s, "heights");
      ASSERT_TRUE(list && GST_VALUE_HOLDS_ARRAY(list));
      heights.clear();
      for (guint i = 0; i < gst_value_array_get_size(list); ++i)
        heights.push_back(g_value_get_double(gst_value_array_get_value(list, i)));
    }
    gst_event_unref(e);
  }
  EXPECT_EQ(events, 1) << "sent when the tracker is built, not per frame";
  // One value per frame row: the image height of the shortest person accepted (min-height).
  std::vector<double> expected;
  locomotion::person_image_heights(cam, 1.6, expected);
  ASSERT_EQ(heights.size(), size_t(cam.image_size().height));
  for (size_t y = 0; y < heights.size(); ++y)
    EXPECT_NEAR(heights[y], expected[y], 1e-9) << "row " << y;
}

TEST(HumanTrack, WithoutMaskItWarnsOnceAndPassesFramesOn)
{
  PipelineRun run("humantrack camera=" + default_camera());
  const locomotion::Camera cam = locomotion::Camera::load(default_camera());
  for (int i = 0; i < 3; ++i) {
    GstBuffer *out =
        gst_harness_push_and_pull(run.h, person_frame(cam, 0, 9, i, GST_SECOND / 10, false));
    ASSERT_NE(out, nullptr);
    EXPECT_EQ(gst_buffer_get_loco_track_meta(out), nullptr);
    gst_buffer_unref(out);
  }
  int warnings = 0;
  while (GstMessage *m = gst_bus_pop_filtered(run.bus, GST_MESSAGE_WARNING)) {
    GError *err = nullptr;
    gchar *dbg = nullptr;
    gst_message_parse_warning(m, &err, &dbg);
    EXPECT_NE(std::string(dbg).find("bgsub"), std::string::npos) << dbg;
    g_error_free(err);
    g_free(dbg);
    gst_message_unref(m);
    ++warnings;
  }
  EXPECT_EQ(warnings, 1);
}

TEST(HumanTrack, MissingCameraFileIsAClearErrorAtStart)
{
  GstElement *e = gst_element_factory_make("humantrack", nullptr);
  ASSERT_NE(e, nullptr);
  g_object_set(e, "camera", "/nonexistent/camera.yml", nullptr);
  GstBus *bus = gst_bus_new();
  gst_element_set_bus(e, bus);
  EXPECT_EQ(gst_element_set_state(e, GST_STATE_PAUSED), GST_STATE_CHANGE_FAILURE);
  GstMessage *m = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR);
  ASSERT_NE(m, nullptr);
  GError *err = nullptr;
  gchar *dbg = nullptr;
  gst_message_parse_error(m, &err, &dbg);
  EXPECT_NE(std::string(err->message).find("/nonexistent/camera.yml"), std::string::npos)
      << err->message;
  g_error_free(err);
  g_free(dbg);
  gst_message_unref(m);
  gst_element_set_state(e, GST_STATE_NULL);
  gst_element_set_bus(e, nullptr);
  gst_object_unref(bus);
  gst_object_unref(e);
}

namespace
{

// The first message of a type on an element's own bus, text and details ("" when none).
std::string start_failure(const std::string &launch, GstStateChangeReturn &ret)
{
  GstElement *e = gst_parse_launch(launch.c_str(), nullptr);
  if (!e)
    return "cannot make " + launch;
  GstBus *bus = gst_bus_new();
  gst_element_set_bus(e, bus);
  ret = gst_element_set_state(e, GST_STATE_PAUSED);
  const std::string text = first_error(bus);
  gst_element_set_state(e, GST_STATE_NULL);
  gst_element_set_bus(e, nullptr);
  gst_object_unref(bus);
  gst_object_unref(e);
  return text;
}

} // namespace

// Issue 17: settings that made silent nonsense are refused at start, saying what is wrong.
TEST(HumanTrack, NonsenseSettingsFailAtStartSayingWhy)
{
  GstStateChangeReturn ret;
  std::string error = start_failure("humantrack framerate=2147483647/1", ret);
  EXPECT_EQ(ret, GST_STATE_CHANGE_FAILURE);
  EXPECT_NE(error.find("framerate=2147483647/1 is not a capture rate"), std::string::npos) << error;
  error = start_failure("humantrack min-height=1.9 max-height=1.6", ret);
  EXPECT_EQ(ret, GST_STATE_CHANGE_FAILURE);
  EXPECT_NE(error.find("min-height (1.90 m) is above max-height (1.60 m)"), std::string::npos)
      << error;
  error = start_failure("humantrack framerate=30/1 min-height=1.6 max-height=1.9", ret);
  EXPECT_NE(ret, GST_STATE_CHANGE_FAILURE) << error;
}

// Issue 17: min-height set above max-height in PLAYING (perhaps on the way to a new pair) warns
// once and keeps tracking with the heights in use; a consistent pair then applies.
TEST(HumanTrack, InvertedHeightsInPlayingWarnAndKeepTracking)
{
  PipelineRun run("humantrack camera=" + default_camera());
  GstLocoTrack t = walk(run, 1.3, 10, 20);
  ASSERT_EQ(t.status, GST_LOCO_TRACK_CONFIRMED);
  GstElement *track = gst_harness_find_element(run.h, "humantrack");
  g_object_set(track, "min-height", 2.2, nullptr);
  gst_object_unref(track);
  const locomotion::Camera cam = locomotion::Camera::load(default_camera());
  for (int i = 20; i < 30; ++i) {
    GstBuffer *out = gst_harness_push_and_pull(
        run.h, person_frame(cam, -1.5 + 1.3 * i / 10, 9.0, i, GST_SECOND / 10));
    ASSERT_NE(out, nullptr);
    GstLocoTrackMeta *tm = gst_buffer_get_loco_track_meta(out);
    ASSERT_NE(tm, nullptr);
    ASSERT_EQ(tm->n_tracks, 1u) << "frame " << i;
    EXPECT_EQ(tm->tracks[0].status, GST_LOCO_TRACK_CONFIRMED) << "frame " << i;
    gst_buffer_unref(out);
  }
  int warnings = 0, errors = 0;
  while (GstMessage *m = gst_bus_pop(run.bus)) {
    if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_WARNING) {
      GError *err = nullptr;
      gst_message_parse_warning(m, &err, nullptr);
      EXPECT_NE(std::string(err->message).find("min-height (2.20 m) is above max-height (2.00 m)"),
                std::string::npos)
          << err->message;
      g_error_free(err);
      ++warnings;
    }
    errors += GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR;
    gst_message_unref(m);
  }
  EXPECT_EQ(warnings, 1);
  EXPECT_EQ(errors, 0);
}

// Issue 17: after a flushing seek, frame numbers (in the track messages) follow the stream
// position, not a count of the frames seen since start.
TEST(HumanTrack, FrameNumbersFollowTheStreamPositionAfterASeek)
{
  PipelineRun run("humantrack camera=" + default_camera());
  auto started_frame = [&run] {
    guint64 frame = G_MAXUINT64;
    while (GstMessage *m = gst_bus_pop_filtered(run.bus, GST_MESSAGE_ELEMENT)) {
      const GstStructure *s = gst_message_get_structure(m);
      if (gst_structure_has_name(s, "track-started"))
        gst_structure_get_uint64(s, "frame", &frame);
      gst_message_unref(m);
    }
    return frame;
  };
  walk(run, 1.3, 10, 20);
  const guint64 first = started_frame();
  ASSERT_LT(first, 20u);
  ASSERT_TRUE(gst_harness_push_event(run.h, gst_event_new_flush_start()));
  ASSERT_TRUE(gst_harness_push_event(run.h, gst_event_new_flush_stop(TRUE)));
  GstSegment seg;
  gst_segment_init(&seg, GST_FORMAT_TIME);
  ASSERT_TRUE(gst_harness_push_event(run.h, gst_event_new_segment(&seg)));
  walk(run, 1.3, 10, 20); // pts from 0 again: a seek to the start
  // Confirmed as many frames into the replay as the first time: the same frame number, not 20
  // more.
  EXPECT_EQ(started_frame(), first);
}
