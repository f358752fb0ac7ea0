// motionflow in GstHarness: known motion of a textured square inside a track's box.
#include "loco_test_utils.hpp"

#include <gst/check/gstharness.h>
#include <gst/locomotion/locomotion.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <string>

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
  GstMapInfo map;
  gst_buffer_map(fm->data, &map, GST_MAP_READ);
  for (guint r = 0; r < f->rows; ++r)
    for (guint c = 0; c < f->cols; ++c) {
      float dx, dy;
      if (!gst_loco_flow_field_get_vector(fm, f, map.data, c, r, &dx, &dy))
        continue;
      const cv::Point p(int(f->x + c * f->step_x), int(f->y + r * f->step_y));
      if (!inner.contains(p))
        continue;
      ++fc.valid;
      fc.max_err = std::max(fc.max_err, double(cv::norm(cv::Point2f(dx, dy) - truth)));
    }
  gst_buffer_unmap(fm->data, &map);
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
  GstMapInfo map;
  gst_buffer_map(fm->data, &map, GST_MAP_READ);
  int valid = 0;
  for (guint r = 0; r < f->rows; ++r)
    for (guint c = 0; c < f->cols; ++c)
      if (gst_loco_flow_field_get_vector(fm, f, map.data, c, r, nullptr, nullptr)) {
        ++valid;
        const cv::Point p(int(f->x + c * f->step_x), int(f->y + r * f->step_y));
        EXPECT_TRUE(cv::Rect(52, 50, 40, 40).contains(p)) << "measured off the foreground";
      }
  gst_buffer_unmap(fm->data, &map);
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
