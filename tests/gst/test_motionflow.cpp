// SPDX-License-Identifier: LGPL-2.1-or-later
// motionflow in GstHarness: known motion of a textured square inside a track's box; every method
// on real footage.
#include "loco_test_utils.hpp"

#include <gst/app/gstappsink.h>
#include <gst/check/gstharness.h>
#include <gst/locomotion/locomotion.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

using namespace loco_test;

namespace
{

constexpr int kW = 160, kH = 120;

cv::Mat textured_scene(cv::Point top_left)
{
  cv::Mat img(kH, kW, CV_8UC3, cv::Scalar(90, 90, 90));
  cv::Mat tex(40, 40, CV_8UC3);
  cv::theRNG().state = 77;
  cv::randu(tex, 0, 256);
  cv::GaussianBlur(tex, tex, cv::Size(0, 0), 1.2);
  tex.copyTo(img(cv::Rect(top_left, cv::Size(40, 40))));
  return img;
}

// A frame of the square at top_left with a track box (and a mask of the square) attached.
GstBuffer *frame(cv::Point top_left, const GstVideoInfo &info, int index, bool with_mask = true,
                 bool with_tracks = true)
{
  GstBuffer *buf = buffer_from_bgr(textured_scene(top_left), info, index);
  if (with_tracks) {
    GstLocoTrack t{};
    t.tracking_id = 4;
    t.status = GST_LOCO_TRACK_CONFIRMED;
    t.x = top_left.x - 5.0f;
    t.y = top_left.y - 5.0f;
    t.w = 50;
    t.h = 50;
    gst_buffer_add_loco_track_meta(buf, &t, 1);
  }
  if (with_mask) {
    GstBuffer *mask = gst_buffer_new_allocate(nullptr, kW * kH, nullptr);
    GstMapInfo map;
    gst_buffer_map(mask, &map, GST_MAP_WRITE);
    cv::Mat m(kH, kW, CV_8UC1, map.data);
    m.setTo(0);
    m(cv::Rect(top_left, cv::Size(40, 40))).setTo(255);
    gst_buffer_unmap(mask, &map);
    gst_buffer_add_loco_mask_meta(buf, mask, kW, kH, kW, kW, kH);
    gst_buffer_unref(mask);
  }
  return buf;
}

struct FlowCheck {
  int valid = 0, outside = 0;
  double max_err = 0;
};

FlowCheck check_flow(GstBuffer *out, cv::Rect inner, cv::Point2f truth)
{
  FlowCheck fc;
  GstLocoFlowMeta *fm = gst_buffer_get_loco_flow_meta(out);
  EXPECT_NE(fm, nullptr);
  if (!fm)
    return fc;
  const GstLocoFlowField *f = gst_loco_flow_meta_find(fm, 4);
  EXPECT_NE(f, nullptr);
  if (!f)
    return fc;
  const guint index = guint(f - fm->fields);
  for (guint r = 0; r < f->rows; ++r)
    for (guint c = 0; c < f->cols; ++c) {
      float dx, dy;
      gboolean valid = FALSE;
      EXPECT_TRUE(gst_loco_flow_meta_get_vector(fm, index, c, r, &dx, &dy, &valid));
      if (!valid)
        continue;
      const cv::Point p(int(f->x + c * f->step_x), int(f->y + r * f->step_y));
      if (!inner.contains(p))
        continue;
      ++fc.valid;
      fc.max_err = std::max(fc.max_err, double(cv::norm(cv::Point2f(dx, dy) - truth)));
    }
  return fc;
}

GstVideoInfo bgr_info()
{
  GstVideoInfo info;
  gst_video_info_set_format(&info, GST_VIDEO_FORMAT_BGR, kW, kH);
  info.fps_n = 10;
  return info;
}

} // namespace

class MotionFlowFormats : public ::testing::TestWithParam<const char *>
{
};

TEST_P(MotionFlowFormats, SquareMovingThreeRightTwoUp)
{
  GstHarness *h = gst_harness_new_parse(
      (std::string("videoconvert ! video/x-raw,format=") + GetParam() + " ! motionflow").c_str());
  gst_harness_set_src_caps_str(h, caps_string("BGR", kW, kH).c_str());
  const GstVideoInfo info = bgr_info();
  GstBuffer *a = gst_harness_push_and_pull(h, frame({50, 50}, info, 0));
  ASSERT_NE(a, nullptr);
  // The first frame has nothing to compare with: a meta with no fields.
  GstLocoFlowMeta *fm = gst_buffer_get_loco_flow_meta(a);
  ASSERT_NE(fm, nullptr);
  EXPECT_EQ(fm->n_fields, 0u);
  gst_buffer_unref(a);
  GstBuffer *b = gst_harness_push_and_pull(h, frame({53, 48}, info, 1));
  ASSERT_NE(b, nullptr);
  // Inside the square, away from its edges.
  const FlowCheck fc = check_flow(b, cv::Rect(58, 53, 30, 30), {3, -2});
  EXPECT_GT(fc.valid, 150);
  EXPECT_LE(fc.max_err, 0.25);
  gst_buffer_unref(b);
  gst_harness_teardown(h);
}

INSTANTIATE_TEST_SUITE_P(Formats, MotionFlowFormats,
                         ::testing::Values("BGR", "I420", "RGBA", "GRAY8"));

TEST(MotionFlow, StillFrameGivesZeroFlow)
{
  GstHarness *h = gst_harness_new("motionflow");
  gst_harness_set_src_caps_str(h, caps_string("BGR", kW, kH).c_str());
  const GstVideoInfo info = bgr_info();
  gst_buffer_unref(gst_harness_push_and_pull(h, frame({50, 50}, info, 0)));
  GstBuffer *b = gst_harness_push_and_pull(h, frame({50, 50}, info, 1));
  const FlowCheck fc = check_flow(b, cv::Rect(50, 50, 40, 40), {0, 0});
  EXPECT_GT(fc.valid, 300);
  EXPECT_LT(fc.max_err, 0.05);
  gst_buffer_unref(b);
  gst_harness_teardown(h);
}

// Flow is measured between consecutive frames only: after frames missing from the stream (a
// gap in the timestamps), or a discontinuity, the frame has no flow (motion over two frame
// periods is not what the decoder's templates of one show); the next one has it again.
TEST(MotionFlow, NoFlowAcrossMissingFramesOrADiscontinuity)
{
  GstHarness *h = gst_harness_new("motionflow");
  gst_harness_set_src_caps_str(h, caps_string("BGR", kW, kH).c_str());
  const GstVideoInfo info = bgr_info();
  auto fields = [&](GstBuffer *in) {
    GstBuffer *out = gst_harness_push_and_pull(h, in);
    const GstLocoFlowMeta *fm = out ? gst_buffer_get_loco_flow_meta(out) : nullptr;
    const guint n = fm ? fm->n_fields : G_MAXUINT;
    if (out)
      gst_buffer_unref(out);
    return n;
  };
  EXPECT_EQ(fields(frame({50, 50}, info, 0)), 0u) << "nothing to compare with";
  EXPECT_EQ(fields(frame({51, 50}, info, 1)), 1u);
  EXPECT_EQ(fields(frame({54, 50}, info, 4)), 0u) << "frames 2 and 3 never came";
  EXPECT_EQ(fields(frame({55, 50}, info, 5)), 1u);
  GstBuffer *discont = frame({56, 50}, info, 6);
  GST_BUFFER_FLAG_SET(discont, GST_BUFFER_FLAG_DISCONT);
  EXPECT_EQ(fields(discont), 0u) << "a discontinuity";
  EXPECT_EQ(fields(frame({57, 50}, info, 7)), 1u);
  gst_harness_teardown(h);
}

TEST(MotionFlow, FlowOnlyInsideTrackBoxesAndOnForeground)
{
  GstHarness *h = gst_harness_new("motionflow");
  gst_harness_set_src_caps_str(h, caps_string("BGR", kW, kH).c_str());
  const GstVideoInfo info = bgr_info();
  gst_buffer_unref(gst_harness_push_and_pull(h, frame({50, 50}, info, 0)));
  GstBuffer *b = gst_harness_push_and_pull(h, frame({52, 50}, info, 1));
  GstLocoFlowMeta *fm = gst_buffer_get_loco_flow_meta(b);
  ASSERT_NE(fm, nullptr);
  ASSERT_EQ(fm->n_fields, 1u);
  const GstLocoFlowField *f = &fm->fields[0];
  // The field covers the track box (47, 45, 50, 50), nothing else.
  EXPECT_FLOAT_EQ(f->x, 47);
  EXPECT_FLOAT_EQ(f->y, 45);
  EXPECT_EQ(f->cols, 25u);
  EXPECT_EQ(f->rows, 25u);
  int valid = 0;
  for (guint r = 0; r < f->rows; ++r)
    for (guint c = 0; c < f->cols; ++c) {
      gboolean measured = FALSE;
      ASSERT_TRUE(gst_loco_flow_meta_get_vector(fm, 0, c, r, nullptr, nullptr, &measured));
      if (measured) {
        ++valid;
        const cv::Point p(int(f->x + c * f->step_x), int(f->y + r * f->step_y));
        EXPECT_TRUE(cv::Rect(52, 50, 40, 40).contains(p)) << "measured off the foreground";
      }
    }
  EXPECT_GT(valid, 200);
  gst_buffer_unref(b);
  gst_harness_teardown(h);
}

TEST(MotionFlow, WithoutTracksItWarnsAndPassesFramesOn)
{
  GstHarness *h = gst_harness_new("motionflow");
  GstBus *bus = gst_bus_new();
  gst_element_set_bus(h->element, bus);
  gst_harness_set_src_caps_str(h, caps_string("BGR", kW, kH).c_str());
  const GstVideoInfo info = bgr_info();
  for (int i = 0; i < 3; ++i) {
    GstBuffer *b = gst_harness_push_and_pull(h, frame({50, 50}, info, i, true, false));
    ASSERT_NE(b, nullptr);
    EXPECT_EQ(gst_buffer_get_loco_flow_meta(b), nullptr);
    gst_buffer_unref(b);
  }
  int warnings = 0;
  while (GstMessage *m = gst_bus_pop_filtered(bus, GST_MESSAGE_WARNING)) {
    GError *err = nullptr;
    gchar *dbg = nullptr;
    gst_message_parse_warning(m, &err, &dbg);
    EXPECT_NE(std::string(dbg).find("humantrack"), std::string::npos) << dbg;
    g_error_free(err);
    g_free(dbg);
    gst_message_unref(m);
    ++warnings;
  }
  EXPECT_EQ(warnings, 1) << "one warning, not one per frame";
  gst_element_set_bus(h->element, nullptr);
  gst_object_unref(bus);
  gst_harness_teardown(h);
}

TEST(MotionFlow, DisMethodMeasuresTheMotionToo)
{
  GstHarness *h = gst_harness_new_parse("motionflow method=dis");
  gst_harness_set_src_caps_str(h, caps_string("BGR", kW, kH).c_str());
  const GstVideoInfo info = bgr_info();
  gst_buffer_unref(gst_harness_push_and_pull(h, frame({50, 50}, info, 0)));
  GstBuffer *b = gst_harness_push_and_pull(h, frame({53, 48}, info, 1));
  const FlowCheck fc = check_flow(b, cv::Rect(58, 53, 30, 30), {3, -2});
  EXPECT_GT(fc.valid, 150);
  EXPECT_LE(fc.max_err, 0.75);
  gst_buffer_unref(b);
  gst_harness_teardown(h);
}

TEST(MotionFlow, ShowFlowDrawsArrows)
{
  GstHarness *h = gst_harness_new_parse("motionflow show-flow=true");
  gst_harness_set_src_caps_str(h, caps_string("BGR", kW, kH).c_str());
  const GstVideoInfo info = bgr_info();
  gst_buffer_unref(gst_harness_push_and_pull(h, frame({50, 50}, info, 0)));
  GstBuffer *b = gst_harness_push_and_pull(h, frame({53, 48}, info, 1));
  GstMapInfo map;
  gst_buffer_map(b, &map, GST_MAP_READ);
  const cv::Mat expected = textured_scene({53, 48});
  GstVideoFrame vf;
  gst_video_frame_map(&vf, &info, b, GST_MAP_READ);
  cv::Mat pic(kH, kW, CV_8UC3, GST_VIDEO_FRAME_PLANE_DATA(&vf, 0),
              GST_VIDEO_FRAME_PLANE_STRIDE(&vf, 0));
  cv::Mat diff;
  cv::absdiff(pic, expected, diff);
  cv::Mat changed;
  cv::cvtColor(diff, changed, cv::COLOR_BGR2GRAY);
  // Arrows are drawn inside the track box only.
  EXPECT_GT(cv::countNonZero(changed(cv::Rect(48, 43, 50, 50)) > 30), 30);
  cv::Mat outside = changed.clone();
  outside(cv::Rect(36, 31, 74, 74)).setTo(0);
  EXPECT_EQ(cv::countNonZero(outside > 30), 0);
  gst_video_frame_unmap(&vf);
  gst_buffer_unmap(b, &map);
  gst_buffer_unref(b);
  gst_harness_teardown(h);
}

// A frame thinner than DIS's patches: method=dis measures it by block matching, and says so once.
TEST(MotionFlow, DisOnAFrameTooSmallFallsBackWithOneWarning)
{
  constexpr int w = 40, h = 7;
  GstHarness *hn = gst_harness_new_parse("motionflow method=dis search-range=2 block-size=3");
  GstBus *bus = gst_bus_new();
  gst_element_set_bus(hn->element, bus);
  gst_harness_set_src_caps_str(hn, caps_string("BGR", w, h).c_str());
  GstVideoInfo info;
  gst_video_info_set_format(&info, GST_VIDEO_FORMAT_BGR, w, h);
  info.fps_n = 10;
  cv::Mat tex(h, w + 4, CV_8UC3);
  cv::theRNG().state = 5;
  cv::randu(tex, 0, 256);
  cv::GaussianBlur(tex, tex, cv::Size(0, 0), 0.8);
  for (int i = 0; i < 3; ++i) {
    // The texture moves right by one pixel a frame.
    GstBuffer *in = buffer_from_bgr(tex(cv::Rect(3 - i, 0, w, h)).clone(), info, i);
    GstLocoTrack t{};
    t.tracking_id = 2;
    t.status = GST_LOCO_TRACK_CONFIRMED;
    t.w = w;
    t.h = h;
    gst_buffer_add_loco_track_meta(in, &t, 1);
    GstBuffer *out = gst_harness_push_and_pull(hn, in);
    ASSERT_NE(out, nullptr);
    if (i > 0) {
      GstLocoFlowMeta *fm = gst_buffer_get_loco_flow_meta(out);
      ASSERT_NE(fm, nullptr);
      ASSERT_EQ(fm->n_fields, 1u);
      int right = 0;
      for (guint r = 0; r < fm->fields[0].rows; ++r)
        for (guint c = 0; c < fm->fields[0].cols; ++c) {
          float dx, dy;
          gboolean valid = FALSE;
          if (gst_loco_flow_meta_get_vector(fm, 0, c, r, &dx, &dy, &valid) && valid)
            right += std::abs(dx - 1) < 0.25f && std::abs(dy) < 0.25f;
        }
      EXPECT_GT(right, 10) << "frame " << i;
    }
    gst_buffer_unref(out);
  }
  // (Besides the one about the missing mask.)
  int warnings = 0;
  while (GstMessage *m = gst_bus_pop_filtered(bus, GST_MESSAGE_WARNING)) {
    GError *err = nullptr;
    gst_message_parse_warning(m, &err, nullptr);
    warnings += std::string(err->message).find("block matching") != std::string::npos;
    g_error_free(err);
    gst_message_unref(m);
  }
  EXPECT_EQ(warnings, 1);
  gst_element_set_bus(hn->element, nullptr);
  gst_object_unref(bus);
  gst_harness_teardown(hn);
}

namespace
{

// One track's flow in one frame of the footage.
struct TrackFlow {
  int valid = 0;
  cv::Point2f mean;
};

// The first `frames` frames of vtest.avi (PETS 2009 S2.L1 view 1, 768 × 576, from Debian's
// opencv-doc) through bgsub ! humantrack ! motionflow PROPERTIES: each track's flow per
// (frame, tracking id). Fails the test on a pipeline error or a vector that is not finite.
std::map<std::pair<int, guint>, TrackFlow> flow_on_vtest(const std::string &properties, int frames)
{
  std::map<std::pair<int, guint>, TrackFlow> out;
  const char *src = std::getenv("LOCOMOTION_SOURCE_DIR");
  const std::string launch =
      "filesrc location=/usr/share/doc/opencv-doc/examples/data/vtest.avi ! decodebin ! "
      "videoconvert ! bgsub ! humantrack camera=\"" +
      std::string(src ? src : ".") +
      "/examples/cameras/pets09-view001.yml\" framerate=7/1 ! motionflow " + properties +
      " ! appsink name=sink sync=false max-buffers=4";
  GError *err = nullptr;
  GstElement *pipe = gst_parse_launch(launch.c_str(), &err);
  EXPECT_EQ(err, nullptr) << (err ? err->message : "");
  if (err)
    g_error_free(err);
  if (!pipe)
    return out;
  GstElement *sink = gst_bin_get_by_name(GST_BIN(pipe), "sink");
  gst_element_set_state(pipe, GST_STATE_PLAYING);
  for (int n = 0; n < frames; ++n) {
    GstSample *sample = gst_app_sink_pull_sample(GST_APP_SINK(sink));
    if (!sample)
      break;
    GstBuffer *b = gst_sample_get_buffer(sample);
    GstLocoFlowMeta *fm = gst_buffer_get_loco_flow_meta(b);
    EXPECT_NE(fm, nullptr) << "frame " << n;
    GstMapInfo map;
    if (fm && fm->data && gst_buffer_map(fm->data, &map, GST_MAP_READ)) {
      for (guint i = 0; i < fm->n_fields; ++i) {
        const GstLocoFlowField *f = &fm->fields[i];
        TrackFlow &tf = out[{n, f->tracking_id}];
        cv::Point2f sum(0, 0);
        for (guint r = 0; r < f->rows; ++r)
          for (guint c = 0; c < f->cols; ++c) {
            float dx, dy;
            gboolean valid = FALSE;
            EXPECT_TRUE(gst_loco_flow_meta_get_vector_mapped(fm, &map, i, c, r, &dx, &dy, &valid));
            if (!valid)
              continue;
            EXPECT_TRUE(std::isfinite(dx) && std::isfinite(dy)) << properties << " frame " << n;
            sum += cv::Point2f(dx, dy);
            ++tf.valid;
          }
        if (tf.valid)
          tf.mean = sum / tf.valid;
      }
      gst_buffer_unmap(fm->data, &map);
    }
    gst_sample_unref(sample);
  }
  if (const std::string error = loco_test::take_pipeline_error(pipe); !error.empty())
    ADD_FAILURE() << properties << ": " << error;
  gst_element_set_state(pipe, GST_STATE_NULL);
  gst_object_unref(sink);
  gst_object_unref(pipe);
  return out;
}

// Correlation of two series.
double correlation(const std::vector<double> &a, const std::vector<double> &b)
{
  const double ma = std::accumulate(a.begin(), a.end(), 0.0) / a.size();
  const double mb = std::accumulate(b.begin(), b.end(), 0.0) / b.size();
  double ab = 0, aa = 0, bb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    ab += (a[i] - ma) * (b[i] - mb);
    aa += (a[i] - ma) * (a[i] - ma);
    bb += (b[i] - mb) * (b[i] - mb);
  }
  return ab / std::sqrt(aa * bb);
}

double median(std::vector<double> v)
{
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

} // namespace

// Every method of motionflow (read from the element, so a new one is tested too) on the first
// 8 s of vtest.avi: the people walking there are measured in every frame they are tracked, and
// each method agrees with block matching (the paper's) on how each person moves (their mean
// flow, about 3.6 px a frame).
TEST(MotionFlow, EveryMethodOnRealFootage)
{
  constexpr int kFrames = 80;
  const auto reference = flow_on_vtest("method=block-matching", kFrames);
  int measured = 0;
  for (const auto &[key, tf] : reference)
    measured += tf.valid > 0;
  ASSERT_GT(measured, 150) << "track-frames with flow";

  GstElement *e = gst_element_factory_make("motionflow", nullptr);
  ASSERT_NE(e, nullptr);
  GParamSpec *spec = g_object_class_find_property(G_OBJECT_GET_CLASS(e), "method");
  GEnumClass *methods = G_ENUM_CLASS(g_type_class_ref(spec->value_type));
  for (guint m = 0; m < methods->n_values; ++m) {
    const char *method = methods->values[m].value_nick;
    const auto flow = flow_on_vtest(std::string("method=") + method, kFrames);
    EXPECT_EQ(flow.size(), reference.size()) << method << ": the same tracks";
    std::vector<double> diff, speed, dx, ref_dx;
    int with_flow = 0;
    for (const auto &[key, tf] : flow) {
      with_flow += tf.valid > 0;
      const auto ref = reference.find(key);
      if (tf.valid <= 20 || ref == reference.end() || ref->second.valid <= 20)
        continue;
      diff.push_back(cv::norm(tf.mean - ref->second.mean));
      speed.push_back(cv::norm(ref->second.mean));
      dx.push_back(tf.mean.x);
      ref_dx.push_back(ref->second.mean.x);
    }
    EXPECT_GE(with_flow, measured * 9 / 10) << method;
    ASSERT_GT(diff.size(), 100u) << method;
    EXPECT_LT(median(diff), 0.25 * median(speed)) << method << ": median difference (px)";
    EXPECT_GT(correlation(dx, ref_dx), 0.8) << method << ": horizontal mean flow";
  }
  g_type_class_unref(methods);
  gst_object_unref(e);
}

// search=coarse-to-fine on the same 8 s of vtest.avi measures the same people in nearly every
// track-frame and agrees with the exhaustive search on how each of them moves.
TEST(MotionFlow, CoarseToFineAgreesWithExhaustiveOnRealFootage)
{
  constexpr int kFrames = 80;
  const auto reference = flow_on_vtest("search=exhaustive", kFrames);
  const auto flow = flow_on_vtest("search=coarse-to-fine", kFrames);
  EXPECT_EQ(flow.size(), reference.size()) << "the same tracks";
  std::vector<double> diff, speed, valid_ratio;
  for (const auto &[key, tf] : flow) {
    const auto ref = reference.find(key);
    if (ref == reference.end() || ref->second.valid <= 20)
      continue;
    valid_ratio.push_back(double(tf.valid) / ref->second.valid);
    diff.push_back(cv::norm(tf.mean - ref->second.mean));
    speed.push_back(cv::norm(ref->second.mean));
  }
  ASSERT_GT(diff.size(), 100u);
  EXPECT_GT(median(valid_ratio), 0.9) << "samples measured, against the exhaustive search";
  EXPECT_LT(median(diff), 0.1 * median(speed)) << "median difference of the mean flow (px)";
}

// The search property: its default, read back, and a bad value refused saying what is wrong
// (the value keeps what it was).
TEST(MotionFlow, SearchPropertyReadsBackAndRefusesBadValues)
{
  GstElement *e = gst_element_factory_make("motionflow", nullptr);
  ASSERT_NE(e, nullptr);
  GParamSpec *spec = g_object_class_find_property(G_OBJECT_GET_CLASS(e), "search");
  ASSERT_NE(spec, nullptr);
  EXPECT_NE(std::string(g_param_spec_get_blurb(spec)).find("default exhaustive"),
            std::string::npos);
  const auto nick = [&] {
    gint v = -1;
    g_object_get(e, "search", &v, nullptr);
    GEnumClass *k = G_ENUM_CLASS(g_type_class_ref(spec->value_type));
    GEnumValue *ev = g_enum_get_value(k, v);
    std::string n = ev ? ev->value_nick : "?";
    g_type_class_unref(k);
    return n;
  };
  EXPECT_EQ(nick(), "exhaustive");
  gst_util_set_object_arg(G_OBJECT(e), "search", "coarse-to-fine");
  EXPECT_EQ(nick(), "coarse-to-fine");

  // An out-of-range value: GObject warns, naming the property, and keeps the old value.
  std::string warning;
  const guint handler = g_log_set_handler(
      "GLib-GObject", GLogLevelFlags(G_LOG_LEVEL_WARNING | G_LOG_LEVEL_CRITICAL),
      [](const gchar *, GLogLevelFlags, const gchar *message, gpointer data) {
        *static_cast<std::string *>(data) = message;
      },
      &warning);
  g_object_set(e, "search", 7, nullptr);
  g_log_remove_handler("GLib-GObject", handler);
  EXPECT_NE(warning.find("'search'"), std::string::npos) << warning;
  EXPECT_EQ(nick(), "coarse-to-fine");
  gst_object_unref(e);

  // From a launch line, an unknown name is an error that names the property and the value.
  GError *err = nullptr;
  GstElement *pipe = gst_parse_launch("fakesrc ! motionflow search=sideways ! fakesink", &err);
  ASSERT_NE(err, nullptr);
  EXPECT_NE(std::string(err->message).find("search"), std::string::npos) << err->message;
  EXPECT_NE(std::string(err->message).find("sideways"), std::string::npos) << err->message;
  g_error_free(err);
  if (pipe)
    gst_object_unref(pipe);
}

// The harness's square moving 3 right and 2 up, measured by the coarse to fine search.
TEST(MotionFlow, CoarseToFineMeasuresTheSquare)
{
  GstHarness *h = gst_harness_new_parse("motionflow search=coarse-to-fine");
  gst_harness_set_src_caps_str(h, caps_string("BGR", kW, kH).c_str());
  const GstVideoInfo info = bgr_info();
  gst_buffer_unref(gst_harness_push_and_pull(h, frame({50, 50}, info, 0)));
  GstBuffer *b = gst_harness_push_and_pull(h, frame({53, 48}, info, 1));
  ASSERT_NE(b, nullptr);
  const FlowCheck fc = check_flow(b, cv::Rect(58, 53, 30, 30), {3, -2});
  EXPECT_GT(fc.valid, 150);
  EXPECT_LE(fc.max_err, 0.25);
  gst_buffer_unref(b);
  gst_harness_teardown(h);
}
