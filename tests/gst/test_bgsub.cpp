// SPDX-License-Identifier: LGPL-2.1-or-later
// bgsub in GstHarness: masks against known foreground, in every accepted format and stride.
#include "loco_test_utils.hpp"
#include "../common/test_images.hpp"

#include <gst/check/gstharness.h>
#include <gst/locomotion/locomotion.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <functional>
#include <string>
#include <vector>

using namespace loco_test;

namespace
{

struct Harness {
  GstHarness *h;
  explicit Harness(const std::string &launch) : h(gst_harness_new_parse(launch.c_str())) {}
  ~Harness() { gst_harness_teardown(h); }
};

// Pushes the moving-square scene (BGR frames of `size`) through h; returns the last output
// buffer (caller unrefs) and the last square.
GstBuffer *run_square_scene(GstHarness *h, cv::Size size, int frames, cv::Rect &square,
                            const char *in_format = "BGR")
{
  gst_harness_set_src_caps_str(h, caps_string(in_format, size.width, size.height).c_str());
  GstVideoInfo info;
  GstCaps *caps = gst_caps_from_string(caps_string(in_format, size.width, size.height).c_str());
  gst_video_info_from_caps(&info, caps);
  gst_caps_unref(caps);
  const cv::Mat bg = make_background(size);
  GstBuffer *out = nullptr;
  for (int i = 0; i < frames; ++i) {
    if (out)
      gst_buffer_unref(out);
    out = gst_harness_push_and_pull(
        h, buffer_from_bgr(moving_square_frame(bg, i, 40, square), info, i));
    if (!out)
      return nullptr;
  }
  return out;
}

// Foreground fraction of a 40 × 40 region moving over bg (frames 40-59 of 60, painted by paint)
// in the last mask of `launch`, and that mask's blob count.
struct RegionResult {
  double foreground = -1;
  guint blobs = 0;
};

RegionResult moving_region(const std::string &launch, const cv::Mat &bg,
                           const std::function<void(cv::Mat &)> &paint, bool noise)
{
  Harness t(launch);
  gst_harness_set_src_caps_str(t.h, caps_string("BGR", bg.cols, bg.rows).c_str());
  GstVideoInfo info;
  gst_video_info_set_format(&info, GST_VIDEO_FORMAT_BGR, bg.cols, bg.rows);
  GstBuffer *out = nullptr;
  cv::Rect region;
  for (int i = 0; i < 60; ++i) {
    cv::Mat frame = noise ? frame_with_square(bg, {}, 500u + unsigned(i)) : bg.clone();
    if (i >= 40) {
      region = cv::Rect(20 + 4 * (i - 40), 30, 40, 40);
      cv::Mat roi = frame(region);
      paint(roi);
    }
    if (out)
      gst_buffer_unref(out);
    out = gst_harness_push_and_pull(t.h, buffer_from_bgr(frame, info, i));
    if (!out)
      return {};
  }
  RegionResult r;
  if (GstLocoMaskMeta *meta = gst_buffer_get_loco_mask_meta(out)) {
    r.foreground = cv::countNonZero(mask_at_frame_size(meta)(region) == GST_LOCO_MASK_FOREGROUND) /
                   double(region.area());
    r.blobs = meta->n_blobs;
  }
  gst_buffer_unref(out);
  return r;
}

} // namespace

class BgSubFormats : public ::testing::TestWithParam<const char *>
{
};

// Every format bgsub lists, at a width that is not a multiple of 4 (rows are padded).
TEST_P(BgSubFormats, MovingSquareIsFoundWithPaddedStrides)
{
  const std::string format = GetParam();
  Harness t("videoconvert ! video/x-raw,format=" + format + " ! bgsub");
  cv::Rect square;
  GstBuffer *out = run_square_scene(t.h, {157, 118}, 80, square);
  ASSERT_NE(out, nullptr);
  GstLocoMaskMeta *meta = gst_buffer_get_loco_mask_meta(out);
  ASSERT_NE(meta, nullptr);
  EXPECT_EQ(meta->frame_width, 157u);
  EXPECT_EQ(meta->frame_height, 118u);
  EXPECT_GE(iou(mask_at_frame_size(meta), square), 0.8) << format;
  ASSERT_EQ(meta->n_blobs, 1u) << format;
  EXPECT_NEAR(meta->blobs[0].x, square.x, 2);
  EXPECT_NEAR(meta->blobs[0].y, square.y, 2);
  EXPECT_NEAR(meta->blobs[0].width, square.width, 3);
  EXPECT_NEAR(meta->blobs[0].cx, square.x + square.width / 2.0 - 0.5, 1.5);
  gst_buffer_unref(out);
}

INSTANTIATE_TEST_SUITE_P(AllFormats, BgSubFormats,
                         ::testing::Values("I420", "YV12", "NV12", "GRAY8", "BGR", "RGB", "BGRx",
                                           "BGRA", "RGBx", "RGBA"));

TEST(BgSub, FramePassesUnchanged)
{
  Harness t("bgsub");
  const cv::Size size(96, 64);
  gst_harness_set_src_caps_str(t.h, caps_string("BGRx", size.width, size.height).c_str());
  GstVideoInfo info;
  gst_video_info_set_format(&info, GST_VIDEO_FORMAT_BGRx, size.width, size.height);
  const cv::Mat bg = make_background(size);
  GstBuffer *in = buffer_from_bgr(bg, info, 0);
  GstBuffer *copy = gst_buffer_copy_deep(in);
  GstBuffer *out = gst_harness_push_and_pull(t.h, in);
  ASSERT_NE(out, nullptr);
  GstMapInfo a, b;
  gst_buffer_map(out, &a, GST_MAP_READ);
  gst_buffer_map(copy, &b, GST_MAP_READ);
  ASSERT_EQ(a.size, b.size);
  EXPECT_EQ(memcmp(a.data, b.data, a.size), 0);
  gst_buffer_unmap(out, &a);
  gst_buffer_unmap(copy, &b);
  EXPECT_NE(gst_buffer_get_loco_mask_meta(out), nullptr);
  gst_buffer_unref(out);
  gst_buffer_unref(copy);
}

TEST(BgSub, ShadowIsNotForeground)
{
  for (bool detect : {true, false}) {
    // A moving cast shadow: the background darkened by one factor on every channel.
    const RegionResult r = moving_region(
        std::string("bgsub detect-shadows=") + (detect ? "true" : "false"),
        make_background({160, 120}), [](cv::Mat &roi) { roi.convertTo(roi, -1, 0.65, 0); }, true);
    ASSERT_GE(r.foreground, 0) << "no output or no mask meta";
    if (detect) {
      EXPECT_LT(r.foreground, 0.05);
      EXPECT_EQ(r.blobs, 0u);
    } else {
      EXPECT_GT(r.foreground, 0.8);
    }
  }
}

TEST(BgSub, HalfScaleGivesTheSameAnswer)
{
  cv::Rect square;
  Harness full("bgsub");
  GstBuffer *a = run_square_scene(full.h, {320, 240}, 80, square);
  Harness half("bgsub scale=0.5");
  GstBuffer *b = run_square_scene(half.h, {320, 240}, 80, square);
  ASSERT_TRUE(a && b);
  GstLocoMaskMeta *ma = gst_buffer_get_loco_mask_meta(a), *mb = gst_buffer_get_loco_mask_meta(b);
  ASSERT_TRUE(ma && mb);
  EXPECT_EQ(mb->mask_width, 160u);
  EXPECT_EQ(mb->frame_width, 320u);
  EXPECT_EQ(mb->frame_height, 240u);
  const cv::Mat mask_a = mask_at_frame_size(ma), mask_b = mask_at_frame_size(mb);
  EXPECT_GE(iou(mask_b, square), 0.75);
  const double inter = cv::countNonZero((mask_a == 255) & (mask_b == 255));
  const double uni = cv::countNonZero((mask_a == 255) | (mask_b == 255));
  EXPECT_GE(inter / uni, 0.8);
  ASSERT_EQ(mb->n_blobs, 1u);
  ASSERT_EQ(ma->n_blobs, 1u);
  EXPECT_NEAR(mb->blobs[0].x, ma->blobs[0].x, 3);
  EXPECT_NEAR(mb->blobs[0].width, ma->blobs[0].width, 4);
  EXPECT_NEAR(mb->blobs[0].cx, ma->blobs[0].cx, 1.5);
  EXPECT_NEAR(double(mb->blobs[0].area), double(ma->blobs[0].area), ma->blobs[0].area * 0.25);
  gst_buffer_unref(a);
  gst_buffer_unref(b);
}

TEST(BgSub, ResolutionChangeMidStream)
{
  Harness t("bgsub");
  cv::Rect square;
  GstBuffer *a = run_square_scene(t.h, {160, 120}, 50, square);
  ASSERT_NE(a, nullptr);
  gst_buffer_unref(a);
  // New caps: the model restarts at the new size and finds the square again.
  GstBuffer *b = run_square_scene(t.h, {200, 150}, 80, square);
  ASSERT_NE(b, nullptr);
  GstLocoMaskMeta *meta = gst_buffer_get_loco_mask_meta(b);
  ASSERT_NE(meta, nullptr);
  EXPECT_EQ(meta->frame_width, 200u);
  EXPECT_EQ(meta->mask_width, 200u);
  EXPECT_EQ(meta->mask_height, 150u);
  EXPECT_GE(iou(mask_at_frame_size(meta), square), 0.8);
  gst_buffer_unref(b);
}

TEST(BgSub, ShowMaskPaintsTheMask)
{
  Harness t("bgsub show-mask=true");
  cv::Rect square;
  GstBuffer *out = run_square_scene(t.h, {160, 120}, 80, square, "BGRx");
  ASSERT_NE(out, nullptr);
  GstLocoMaskMeta *meta = gst_buffer_get_loco_mask_meta(out);
  ASSERT_NE(meta, nullptr);
  const cv::Mat mask = mask_at_frame_size(meta);
  GstVideoInfo info;
  gst_video_info_set_format(&info, GST_VIDEO_FORMAT_BGRx, 160, 120);
  GstVideoFrame frame;
  ASSERT_TRUE(gst_video_frame_map(&frame, &info, out, GST_MAP_READ));
  cv::Mat pic(120, 160, CV_8UC4, GST_VIDEO_FRAME_PLANE_DATA(&frame, 0),
              GST_VIDEO_FRAME_PLANE_STRIDE(&frame, 0));
  cv::Mat gray;
  cv::cvtColor(pic, gray, cv::COLOR_BGRA2GRAY);
  EXPECT_EQ(cv::countNonZero(gray != mask), 0);
  EXPECT_GE(iou(gray, square), 0.8);
  gst_video_frame_unmap(&frame);
  gst_buffer_unref(out);
}

TEST(BgSub, KnnMethodFindsTheSquare)
{
  Harness t("bgsub method=knn var-threshold=400");
  cv::Rect square;
  GstBuffer *out = run_square_scene(t.h, {160, 120}, 80, square);
  ASSERT_NE(out, nullptr);
  GstLocoMaskMeta *meta = gst_buffer_get_loco_mask_meta(out);
  ASSERT_NE(meta, nullptr);
  EXPECT_GE(iou(mask_at_frame_size(meta), square), 0.8);
  gst_buffer_unref(out);
}

TEST(BgSub, MinBlobAreaDropsSmallRegions)
{
  // The 24×24 square (576 px) is below a 1000 px minimum: no blob, empty mask.
  Harness t("bgsub min-blob-area=1000");
  cv::Rect square;
  GstBuffer *out = run_square_scene(t.h, {160, 120}, 80, square);
  ASSERT_NE(out, nullptr);
  GstLocoMaskMeta *meta = gst_buffer_get_loco_mask_meta(out);
  ASSERT_NE(meta, nullptr);
  EXPECT_EQ(meta->n_blobs, 0u);
  EXPECT_EQ(cv::countNonZero(mask_at_frame_size(meta) == 255), 0);
  gst_buffer_unref(out);
}

namespace
{

// Frame i of a figure scene (the figure appears at frame 30), k times 160 x 120 in size.
using DrawFigure = std::function<void(cv::Mat &frame, int i, int k)>;

// A far person (a body 4 px wide over legs 2 px wide, 24 px tall in all; k times that) walking
// over the moving-square background.
void draw_thin_figure(cv::Mat &frame, int i, int k)
{
  if (i < 30)
    return;
  const int x = 40 + 2 * (i - 30);
  frame(cv::Rect(x * k, 50 * k, 4 * k, 12 * k)).setTo(cv::Scalar(240, 240, 250));
  frame(cv::Rect((x - 1) * k, 62 * k, 2 * k, 12 * k)).setTo(cv::Scalar(240, 240, 250));
  frame(cv::Rect((x + 3) * k, 62 * k, 2 * k, 12 * k)).setTo(cv::Scalar(240, 240, 250));
}

// The scene's figure after `heights` (frame pixels per frame row, as humantrack sends them)
// reached bgsub as humantrack's upstream event; the last mask's blob count.
guint figure_blobs(const std::string &launch, const std::vector<double> *heights, int k,
                   const cv::Mat &bg, const DrawFigure &draw)
{
  Harness t(launch);
  const cv::Size size = bg.size();
  gst_harness_set_src_caps_str(t.h, caps_string("BGR", size.width, size.height).c_str());
  GstVideoInfo info;
  gst_video_info_set_format(&info, GST_VIDEO_FORMAT_BGR, size.width, size.height);
  GstBuffer *out = nullptr;
  for (int i = 0; i < 40; ++i) {
    cv::Mat frame = bg.clone();
    draw(frame, i, k);
    if (out)
      gst_buffer_unref(out);
    out = gst_harness_push_and_pull(t.h, buffer_from_bgr(frame, info, i));
    if (!out)
      return G_MAXUINT;
    if (i == 0 && heights) {
      // humantrack's event (gstlocoevents.h): one double per frame row.
      GValue list = G_VALUE_INIT;
      gst_value_array_init(&list, heights->size());
      for (double v : *heights) {
        GValue dv = G_VALUE_INIT;
        g_value_init(&dv, G_TYPE_DOUBLE);
        g_value_set_double(&dv, v);
        gst_value_array_append_and_take_value(&list, &dv);
      }
      GstStructure *st = gst_structure_new_empty("locomotion-person-heights");
      gst_structure_take_value(st, "heights", &list);
      EXPECT_TRUE(gst_harness_push_upstream_event(
          t.h, gst_event_new_custom(GST_EVENT_CUSTOM_UPSTREAM, st)));
    }
  }
  GstLocoMaskMeta *meta = gst_buffer_get_loco_mask_meta(out);
  const guint n = meta ? meta->n_blobs : G_MAXUINT;
  gst_buffer_unref(out);
  return n;
}

guint thin_figure_blobs(const std::string &launch, const std::vector<double> *heights, int k = 1)
{
  return figure_blobs(launch, heights, k, make_background(cv::Size(160 * k, 120 * k)),
                      draw_thin_figure);
}

} // namespace

TEST(BgSub, CleanupFitsTheSizeOfPeopleHumantrackGives)
{
  // People 24 px tall on every row: the legs are not opened away, and the figure (96 px) is
  // kept although below min-blob-area (a fifth of the box of such a person, 29 px, is enough).
  const std::vector<double> small(120, 24.0);
  EXPECT_EQ(thin_figure_blobs("bgsub", &small), 1u);
  // Without the event, or with fit-cleanup off, the opening erases the legs and the body alone
  // is below min-blob-area.
  EXPECT_EQ(thin_figure_blobs("bgsub", nullptr), 0u);
  EXPECT_EQ(thin_figure_blobs("bgsub fit-cleanup=false", &small), 0u);
  // Heights are of frame rows and pixels: at scale 0.5 the figure twice as large in a frame
  // twice as large is the same in processed pixels, and so are people 48 px tall.
  const std::vector<double> small_at_2(240, 48.0);
  EXPECT_EQ(thin_figure_blobs("bgsub scale=0.5 min-blob-area=200", &small_at_2, 2), 1u);
  EXPECT_EQ(thin_figure_blobs("bgsub scale=0.5 min-blob-area=200", nullptr, 2), 0u);
}

TEST(BgSub, UprightShadowIsAPersonWhereHumantrackGivesHeights)
{
  // A far person in dark clothes on a flat ground (5 x 24 px at 0.7 of its brightness): MOG2
  // takes all of them for shadow, and the flat ground leaves the texture test nothing to go by.
  const cv::Mat ground(120, 160, CV_8UC3, cv::Scalar(140, 150, 160));
  auto dark_figure = [](cv::Mat &frame, int i, int) {
    if (i >= 30)
      frame(cv::Rect(40 + 2 * (i - 30), 50, 5, 24)).setTo(cv::Scalar(98, 105, 112));
  };
  const std::vector<double> small(120, 24.0);
  EXPECT_EQ(figure_blobs("bgsub", &small, 1, ground, dark_figure), 1u);
  // It is not fit-cleanup's: on with that off too.
  EXPECT_EQ(
      figure_blobs("bgsub fit-cleanup=false min-blob-area=50", &small, 1, ground, dark_figure), 1u);
  EXPECT_EQ(figure_blobs("bgsub upright-shadow=0", &small, 1, ground, dark_figure), 0u);
  EXPECT_EQ(figure_blobs("bgsub", nullptr, 1, ground, dark_figure), 0u);
}

TEST(BgSub, PropertiesRoundTrip)
{
  GstElement *e = gst_element_factory_make("bgsub", nullptr);
  ASSERT_NE(e, nullptr);
  g_object_set(e, "history", 200, "var-threshold", 25.0, "learning-rate", 0.01, "scale", 0.5,
               "detect-shadows", FALSE, "shadow-threshold", 0.7, "morph-size", 5, "min-blob-area",
               42, "show-mask", TRUE, "method", 1, "in-place-time", 1.5, "fit-cleanup", FALSE,
               "upright-shadow", 0.3, nullptr);
  gint history, morph, area, method;
  gdouble var, rate, scale, tau, in_place, upright;
  gboolean shadows, show, fit;
  g_object_get(e, "history", &history, "var-threshold", &var, "learning-rate", &rate, "scale",
               &scale, "detect-shadows", &shadows, "shadow-threshold", &tau, "morph-size", &morph,
               "min-blob-area", &area, "show-mask", &show, "method", &method, "in-place-time",
               &in_place, "fit-cleanup", &fit, "upright-shadow", &upright, nullptr);
  EXPECT_EQ(history, 200);
  EXPECT_DOUBLE_EQ(upright, 0.3);
  EXPECT_FALSE(fit);
  EXPECT_DOUBLE_EQ(in_place, 1.5);
  EXPECT_DOUBLE_EQ(var, 25.0);
  EXPECT_DOUBLE_EQ(rate, 0.01);
  EXPECT_DOUBLE_EQ(scale, 0.5);
  EXPECT_FALSE(shadows);
  EXPECT_DOUBLE_EQ(tau, 0.7);
  EXPECT_EQ(morph, 5);
  EXPECT_EQ(area, 42);
  EXPECT_TRUE(show);
  EXPECT_EQ(method, 1);
  gst_object_unref(e);
}

TEST(BgSub, ShadowCorrelationTellsClothFromShadow)
{
  // Cloth of the ground's colour at 0.6 of its brightness hides the ground's tiles: shadow to
  // MOG2, foreground once shadow-correlation asks a shadow to show the ground's texture.
  auto cloth = [](cv::Mat &roi) {
    roi.setTo(cv::Scalar(0.6 * 130 * 0.95, 0.6 * 130, 0.6 * 130 * 1.05));
  };
  const cv::Mat ground = loco_test_images::textured_ground({160, 120});
  const RegionResult with_test = moving_region("bgsub", ground, cloth, false);
  const RegionResult without = moving_region("bgsub shadow-correlation=0", ground, cloth, false);
  ASSERT_GE(with_test.foreground, 0) << "no output or no mask meta";
  ASSERT_GE(without.foreground, 0) << "no output or no mask meta";
  EXPECT_GT(with_test.foreground, 0.7) << "default properties";
  EXPECT_LT(without.foreground, 0.1) << "shadow-correlation=0";

  GstElement *e = gst_element_factory_make("bgsub", nullptr);
  ASSERT_NE(e, nullptr);
  g_object_set(e, "shadow-correlation", 0.55, "shadow-window", 8, "shadow-texture", 3.0, nullptr);
  gdouble corr, texture;
  gint window;
  g_object_get(e, "shadow-correlation", &corr, "shadow-window", &window, "shadow-texture", &texture,
               nullptr);
  EXPECT_DOUBLE_EQ(corr, 0.55);
  EXPECT_EQ(window, 9) << "an even window is rounded up to the next odd side";
  EXPECT_DOUBLE_EQ(texture, 3.0);
  gst_object_unref(e);
}

TEST(BgSub, UnsupportedFormatIsRefusedAtNegotiation)
{
  Harness t("bgsub");
  gst_harness_set_src_caps_str(t.h, "video/x-raw,format=UYVY,width=64,height=48,framerate=10/1");
  GstBuffer *buf = gst_buffer_new_allocate(nullptr, 64 * 48 * 2, nullptr);
  EXPECT_EQ(gst_harness_push(t.h, buf), GST_FLOW_NOT_NEGOTIATED);
}

// bgsub answers QoS (the base class's qos property, on by default): once the sink says frames
// reach it late (a QoS event up to bgsub), a frame already late is dropped before any work, with
// a QoS message, and the next one passes marked a discontinuity; qos=false passes every frame.
TEST(BgSub, AnswersQosByDroppingLateFrames)
{
  for (const bool qos : {true, false}) {
    SCOPED_TRACE(qos ? "qos=true (default)" : "qos=false");
    Harness t(qos ? "bgsub" : "bgsub qos=false");
    GstBus *bus = gst_bus_new();
    gst_element_set_bus(t.h->element, bus);
    gst_harness_set_src_caps_str(t.h, caps_string("BGR", 160, 120).c_str());
    GstVideoInfo info;
    gst_video_info_set_format(&info, GST_VIDEO_FORMAT_BGR, 160, 120);
    const cv::Mat bg = make_background(cv::Size(160, 120));
    for (int i = 0; i < 3; ++i)
      gst_buffer_unref(gst_harness_push_and_pull(t.h, buffer_from_bgr(bg, info, i)));
    // The sink saw frame 2 (0.2 s) 0.25 s late: nothing before 0.45 s is in time any more.
    ASSERT_TRUE(gst_harness_push_upstream_event(
        t.h, gst_event_new_qos(GST_QOS_TYPE_UNDERFLOW, 1.5, GST_MSECOND * 250, GST_MSECOND * 200)));
    ASSERT_EQ(gst_harness_push(t.h, buffer_from_bgr(bg, info, 3)), GST_FLOW_OK);
    ASSERT_EQ(gst_harness_push(t.h, buffer_from_bgr(bg, info, 4)), GST_FLOW_OK);
    ASSERT_EQ(gst_harness_push(t.h, buffer_from_bgr(bg, info, 5)), GST_FLOW_OK);
    EXPECT_EQ(gst_harness_buffers_received(t.h), qos ? 4u : 6u);
    GstBuffer *next = nullptr;
    while (GstBuffer *b = gst_harness_try_pull(t.h)) {
      if (next)
        gst_buffer_unref(next);
      next = b;
    }
    ASSERT_NE(next, nullptr);
    EXPECT_EQ(GST_BUFFER_PTS(next), GST_MSECOND * 500);
    EXPECT_EQ(GST_BUFFER_IS_DISCONT(next), qos) << "the frame after the dropped ones";
    EXPECT_NE(gst_buffer_get_loco_mask_meta(next), nullptr);
    gst_buffer_unref(next);
    GstMessage *m = gst_bus_pop_filtered(bus, GST_MESSAGE_QOS);
    EXPECT_EQ(m != nullptr, qos) << "a QoS message for the drops";
    if (m)
      gst_message_unref(m);
    gst_element_set_bus(t.h->element, nullptr);
    gst_object_unref(bus);
  }
}
