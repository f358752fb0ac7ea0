// SPDX-License-Identifier: LGPL-2.1-or-later
// skeletonoverlay in GstHarness: skeletons drawn in the track colour on padded-stride I420,
// NV12, BGRx and RGBA frames (read back with OpenCV's own decoders), nothing drawn elsewhere,
// switches, the one warning without metas, the inset and timeline areas, model-only, and the
// true poses of a generated scene.
#include "loco_test_utils.hpp"
#include "../common/test_data.hpp"

#include <gst/check/gstharness.h>
#include <gst/locomotion/locomotion.h>
#include <gst/video/video.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <locomotion/overlay.hpp>
#include <locomotion/overlay_timeline.hpp>
#include <locomotion/overlay_view.hpp>
#include <locomotion/synth_scene.hpp>
#include <locomotion/synth_truth.hpp>
#include <locomotion/synth_writer.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

using namespace loco_test;
namespace fs = std::filesystem;

namespace
{

constexpr int kW = 322, kH = 240; // odd chroma width, padded strides
constexpr guint kId = 5;
constexpr guint8 kPad = 0x5a; // fills the bytes past each row's width

// Each row padded by 26 pixels past the width (strides wider than GStreamer's default).
GstVideoInfo padded_info(GstVideoFormat fmt)
{
  GstVideoInfo info;
  gst_video_info_set_format(&info, fmt, kW, kH);
  GstVideoAlignment align;
  gst_video_alignment_reset(&align);
  align.padding_right = 26;
  gst_video_info_align(&info, &align);
  info.fps_n = 10;
  info.fps_d = 1;
  return info;
}

cv::Mat plane_of(GstVideoFrame *f, guint plane, int type, int w, int h)
{
  return cv::Mat(h, w, type, GST_VIDEO_FRAME_PLANE_DATA(f, plane),
                 GST_VIDEO_FRAME_PLANE_STRIDE(f, plane));
}

// OpenCV's contiguous I420 (Y, then U, then V) of a BGR image with even size.
cv::Mat i420_of(const cv::Mat &bgr)
{
  cv::Mat yuv;
  cv::cvtColor(bgr, yuv, cv::COLOR_BGR2YUV_I420);
  return yuv;
}

// A buffer of `info` (with a video meta carrying its strides) holding a BGR image.
GstBuffer *buffer_of(const cv::Mat &bgr, const GstVideoInfo &info)
{
  GstBuffer *buf = gst_buffer_new_allocate(nullptr, GST_VIDEO_INFO_SIZE(&info), nullptr);
  gst_buffer_memset(buf, 0, kPad, GST_VIDEO_INFO_SIZE(&info));
  GstVideoInfo writable = info; // the meta API takes non-const arrays
  gst_buffer_add_video_meta_full(buf, GST_VIDEO_FRAME_FLAG_NONE, GST_VIDEO_INFO_FORMAT(&info), kW,
                                 kH, GST_VIDEO_INFO_N_PLANES(&info), writable.offset,
                                 writable.stride);
  GstVideoFrame f;
  EXPECT_TRUE(gst_video_frame_map(&f, &info, buf, GST_MAP_WRITE));
  const int cw = (kW + 1) / 2, ch = kH / 2;
  switch (GST_VIDEO_INFO_FORMAT(&info)) {
  case GST_VIDEO_FORMAT_BGRx: {
    cv::Mat p = plane_of(&f, 0, CV_8UC4, kW, kH);
    cv::cvtColor(bgr, p, cv::COLOR_BGR2BGRA);
    break;
  }
  case GST_VIDEO_FORMAT_RGBA: {
    cv::Mat p = plane_of(&f, 0, CV_8UC4, kW, kH);
    cv::cvtColor(bgr, p, cv::COLOR_BGR2RGBA);
    break;
  }
  case GST_VIDEO_FORMAT_I420:
  case GST_VIDEO_FORMAT_NV12: {
    // 322 is even, so OpenCV's chroma planes are 161 wide like GStreamer's.
    const cv::Mat yuv = i420_of(bgr);
    yuv.rowRange(0, kH).copyTo(plane_of(&f, 0, CV_8UC1, kW, kH));
    const cv::Mat u = yuv.rowRange(kH, kH + kH / 4).reshape(1, ch);
    const cv::Mat v = yuv.rowRange(kH + kH / 4, kH * 3 / 2).reshape(1, ch);
    if (GST_VIDEO_INFO_FORMAT(&info) == GST_VIDEO_FORMAT_I420) {
      u.copyTo(plane_of(&f, 1, CV_8UC1, cw, ch));
      v.copyTo(plane_of(&f, 2, CV_8UC1, cw, ch));
    } else {
      cv::Mat uv = plane_of(&f, 1, CV_8UC2, cw, ch);
      const cv::Mat parts[2] = {u, v};
      cv::merge(parts, 2, uv);
    }
    break;
  }
  default:
    ADD_FAILURE() << "format not handled by the test";
  }
  gst_video_frame_unmap(&f);
  GST_BUFFER_PTS(buf) = 0;
  return buf;
}

// The picture of a buffer as BGR, decoded by OpenCV from the buffer's own planes.
cv::Mat bgr_of(GstBuffer *buf, const GstVideoInfo &info)
{
  GstVideoFrame f;
  EXPECT_TRUE(gst_video_frame_map(&f, &info, buf, GST_MAP_READ));
  cv::Mat out;
  const int cw = (kW + 1) / 2, ch = kH / 2;
  switch (GST_VIDEO_INFO_FORMAT(&info)) {
  case GST_VIDEO_FORMAT_BGRx:
    cv::cvtColor(plane_of(&f, 0, CV_8UC4, kW, kH), out, cv::COLOR_BGRA2BGR);
    break;
  case GST_VIDEO_FORMAT_RGBA:
    cv::cvtColor(plane_of(&f, 0, CV_8UC4, kW, kH), out, cv::COLOR_RGBA2BGR);
    break;
  case GST_VIDEO_FORMAT_I420: {
    cv::Mat packed(kH * 3 / 2, kW, CV_8UC1);
    plane_of(&f, 0, CV_8UC1, kW, kH).copyTo(packed.rowRange(0, kH));
    plane_of(&f, 1, CV_8UC1, cw, ch)
        .clone()
        .reshape(1, kH / 4)
        .copyTo(packed.rowRange(kH, kH + kH / 4));
    plane_of(&f, 2, CV_8UC1, cw, ch)
        .clone()
        .reshape(1, kH / 4)
        .copyTo(packed.rowRange(kH + kH / 4, kH * 3 / 2));
    cv::cvtColor(packed, out, cv::COLOR_YUV2BGR_I420);
    break;
  }
  case GST_VIDEO_FORMAT_NV12: {
    cv::Mat packed(kH * 3 / 2, kW, CV_8UC1);
    plane_of(&f, 0, CV_8UC1, kW, kH).copyTo(packed.rowRange(0, kH));
    plane_of(&f, 1, CV_8UC2, cw, ch)
        .clone()
        .reshape(1, kH / 2)
        .copyTo(packed.rowRange(kH, kH * 3 / 2));
    cv::cvtColor(packed, out, cv::COLOR_YUV2BGR_NV12);
    break;
  }
  default:
    ADD_FAILURE() << "format not handled by the test";
  }
  gst_video_frame_unmap(&f);
  return out;
}

// Bytes of the buffer past each row's width: the element must never write there.
int padding_bytes_changed(GstBuffer *buf, const GstVideoInfo &info)
{
  GstVideoFrame f;
  EXPECT_TRUE(gst_video_frame_map(&f, &info, buf, GST_MAP_READ));
  int changed = 0;
  for (guint p = 0; p < GST_VIDEO_FRAME_N_PLANES(&f); ++p) {
    const guint comp = p; // first component of each plane in these formats
    const int row_bytes =
        GST_VIDEO_FRAME_COMP_WIDTH(&f, comp) * GST_VIDEO_FRAME_COMP_PSTRIDE(&f, comp);
    const guint8 *data = static_cast<const guint8 *>(GST_VIDEO_FRAME_PLANE_DATA(&f, p));
    for (int y = 0; y < GST_VIDEO_FRAME_COMP_HEIGHT(&f, comp); ++y)
      for (int x = row_bytes; x < GST_VIDEO_FRAME_PLANE_STRIDE(&f, p); ++x)
        changed += data[y * GST_VIDEO_FRAME_PLANE_STRIDE(&f, p) + x] != kPad;
  }
  gst_video_frame_unmap(&f);
  return changed;
}

// A person 150 px tall with the feet at (160, 225), arms and legs apart, 1.75 m tall at world
// (2, 6) in 3D.
GstLocoState known_state()
{
  GstLocoState s{};
  s.tracking_id = kId;
  s.mode = GST_LOCO_MODE_WALK;
  s.phase = 8;
  s.state = 8;
  s.confidence = 0.87f;
  const float fx = 160, fy = 225, k = 150.0f / 1.75f;
  // Body-frame offsets: (sideways m, height m); the image puts them at k px per metre.
  const float body[GST_LOCO_N_JOINTS][2] = {
      {0, 0.95f},      {0, 1.2f},      {0, 1.45f},      {0, 1.65f},     {-0.2f, 1.42f},
      {-0.35f, 1.15f}, {-0.45f, 0.9f}, {0.2f, 1.42f},   {0.35f, 1.15f}, {0.45f, 0.9f},
      {-0.1f, 0.92f},  {-0.25f, 0.5f}, {-0.35f, 0.08f}, {-0.45f, 0},    {0.1f, 0.92f},
      {0.25f, 0.5f},   {0.35f, 0.08f}, {0.45f, 0}};
  for (int j = 0; j < GST_LOCO_N_JOINTS; ++j) {
    s.joints2d[j][0] = fx + k * body[j][0];
    s.joints2d[j][1] = fy - k * body[j][1];
    s.joints3d[j][0] = 2.0f + body[j][0];
    s.joints3d[j][1] = 6.0f;
    s.joints3d[j][2] = body[j][1];
  }
  return s;
}

GstLocoTrack known_track()
{
  GstLocoTrack t{};
  t.tracking_id = kId;
  t.status = GST_LOCO_TRACK_CONFIRMED;
  t.x = 115;
  t.y = 80;
  t.w = 90;
  t.h = 150;
  return t;
}

void add_metas(GstBuffer *buf)
{
  const GstLocoTrack t = known_track();
  const GstLocoState s = known_state();
  gst_buffer_add_loco_track_meta(buf, &t, 1);
  gst_buffer_add_loco_state_meta(buf, &s, 1);
}

double colour_distance(const cv::Vec3b &bgr, const locomotion::Rgb &c)
{
  const double db = bgr[0] - c.b, dg = bgr[1] - c.g, dr = bgr[2] - c.r;
  return std::sqrt(db * db + dg * dg + dr * dr);
}

// Columns far from the person, the box and the label.
bool far_from_person(int x)
{
  return x < 95 || x > 260;
}

int pixels_differing(const cv::Mat &a, const cv::Mat &b, const cv::Rect &except, int tol)
{
  int n = 0;
  for (int y = 0; y < a.rows; ++y)
    for (int x = 0; x < a.cols; ++x) {
      if (except.contains({x, y}))
        continue;
      const cv::Vec3b p = a.at<cv::Vec3b>(y, x), q = b.at<cv::Vec3b>(y, x);
      n +=
          std::abs(p[0] - q[0]) > tol || std::abs(p[1] - q[1]) > tol || std::abs(p[2] - q[2]) > tol;
    }
  return n;
}

GstHarness *overlay_harness(const std::string &props, const GstVideoInfo &info)
{
  GstHarness *h = gst_harness_new_parse(("skeletonoverlay " + props).c_str());
  GstCaps *caps = gst_video_info_to_caps(&info);
  gst_harness_set_src_caps(h, caps);
  return h;
}

int count_warnings(GstBus *bus, std::string &last_debug)
{
  int warnings = 0;
  while (GstMessage *m = gst_bus_pop_filtered(bus, GST_MESSAGE_WARNING)) {
    GError *err = nullptr;
    gchar *dbg = nullptr;
    gst_message_parse_warning(m, &err, &dbg);
    last_debug = dbg ? dbg : "";
    g_error_free(err);
    g_free(dbg);
    gst_message_unref(m);
    ++warnings;
  }
  return warnings;
}

} // namespace

class SkeletonOverlayFormats : public ::testing::TestWithParam<GstVideoFormat>
{
};

TEST_P(SkeletonOverlayFormats, BonesTakeTheTrackColourAndFarPixelsStay)
{
  const GstVideoInfo info = padded_info(GetParam());
  ASSERT_GT(GST_VIDEO_INFO_PLANE_STRIDE(&info, 0), kW * GST_VIDEO_INFO_COMP_PSTRIDE(&info, 0))
      << "the test needs padded rows";
  GstHarness *h = overlay_harness("line-width=3", info);
  const cv::Mat scene = make_background(cv::Size(kW, kH), 3);
  GstBuffer *in = buffer_of(scene, info);
  add_metas(in);
  const cv::Mat before = bgr_of(in, info);
  GstBuffer *out = gst_harness_push_and_pull(h, in);
  ASSERT_NE(out, nullptr);
  const cv::Mat after = bgr_of(out, info);

  const locomotion::Rgb colour = locomotion::track_colour(int(kId));
  const GstLocoState s = known_state();
  guint n_pairs = 0;
  const GstLocoJoint(*pairs)[2] = gst_loco_skeleton_get_pairs(&n_pairs);
  int coloured = 0;
  double worst = 0;
  for (guint i = 0; i < n_pairs; ++i) {
    const float mx = 0.5f * (s.joints2d[pairs[i][0]][0] + s.joints2d[pairs[i][1]][0]);
    const float my = 0.5f * (s.joints2d[pairs[i][0]][1] + s.joints2d[pairs[i][1]][1]);
    const cv::Vec3b px = after.at<cv::Vec3b>(cvRound(my), cvRound(mx));
    const double d = colour_distance(px, colour);
    coloured += d < 45;
    worst = std::max(worst, d);
    EXPECT_LT(d, 45) << gst_loco_joint_get_name(pairs[i][0]) << "-"
                     << gst_loco_joint_get_name(pairs[i][1]) << " midpoint is " << px;
  }
  EXPECT_EQ(coloured, int(n_pairs));
  RecordProperty("max_midpoint_colour_distance", std::to_string(worst));
  // Far columns: exactly as they were.
  int changed_far = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      if (far_from_person(x))
        changed_far += before.at<cv::Vec3b>(y, x) != after.at<cv::Vec3b>(y, x);
  EXPECT_EQ(changed_far, 0);
  EXPECT_EQ(padding_bytes_changed(out, info), 0) << "wrote into the stride padding";
  gst_buffer_unref(out);
  gst_harness_teardown(h);
}

INSTANTIATE_TEST_SUITE_P(Formats, SkeletonOverlayFormats,
                         ::testing::Values(GST_VIDEO_FORMAT_I420, GST_VIDEO_FORMAT_NV12,
                                           GST_VIDEO_FORMAT_BGRx, GST_VIDEO_FORMAT_RGBA),
                         [](const auto &p) {
                           return std::string(gst_video_format_to_string(p.param));
                         });

TEST(SkeletonOverlay, DefaultsDrawBoxLabelAndSkeleton)
{
  const GstVideoInfo info = padded_info(GST_VIDEO_FORMAT_BGRx);
  GstHarness *h = overlay_harness("", info);
  const cv::Mat scene = make_background(cv::Size(kW, kH), 3);
  GstBuffer *in = buffer_of(scene, info);
  add_metas(in);
  GstBuffer *out = gst_harness_push_and_pull(h, in);
  const cv::Mat after = bgr_of(out, info);
  const locomotion::Rgb colour = locomotion::track_colour(int(kId));
  // The box's left edge, away from the label and the skeleton.
  EXPECT_LT(colour_distance(after.at<cv::Vec3b>(200, 115), colour), 45);
  // The label's filled background sits just above the box.
  int label_px = 0;
  for (int x = 115; x < 160; ++x)
    label_px += colour_distance(after.at<cv::Vec3b>(77, x), colour) < 45;
  EXPECT_GT(label_px, 10);
  gst_buffer_unref(out);
  gst_harness_teardown(h);
}

TEST(SkeletonOverlay, EverySwitchOffLeavesTheFrameUnchanged)
{
  const GstVideoInfo info = padded_info(GST_VIDEO_FORMAT_I420);
  GstHarness *h = overlay_harness(
      "show-boxes=false show-labels=false show-skeleton=false show-flow=false show-mask=false "
      "show-timeline=false model-only=false view=none",
      info);
  GstBuffer *in = buffer_of(make_background(cv::Size(kW, kH), 4), info);
  add_metas(in);
  GstBuffer *copy = gst_buffer_copy_deep(in);
  GstBuffer *out = gst_harness_push_and_pull(h, in);
  GstMapInfo a, b;
  gst_buffer_map(out, &a, GST_MAP_READ);
  gst_buffer_map(copy, &b, GST_MAP_READ);
  ASSERT_EQ(a.size, b.size);
  EXPECT_EQ(memcmp(a.data, b.data, a.size), 0);
  gst_buffer_unmap(out, &a);
  gst_buffer_unmap(copy, &b);
  gst_buffer_unref(copy);
  gst_buffer_unref(out);
  gst_harness_teardown(h);
}

// A lost track's box is the tracker's prediction, often on empty ground: nothing is drawn.
TEST(SkeletonOverlay, LostTracksAreNotDrawn)
{
  const GstVideoInfo info = padded_info(GST_VIDEO_FORMAT_BGRx);
  GstHarness *h = overlay_harness("", info);
  const cv::Mat scene = make_background(cv::Size(kW, kH), 5);
  GstBuffer *in = buffer_of(scene, info);
  GstLocoTrack t = known_track();
  t.status = GST_LOCO_TRACK_LOST;
  gst_buffer_add_loco_track_meta(in, &t, 1);
  GstBuffer *out = gst_harness_push_and_pull(h, in);
  EXPECT_EQ(pixels_differing(scene, bgr_of(out, info), cv::Rect(), 0), 0);
  gst_buffer_unref(out);
  gst_harness_teardown(h);
}

// As videoconvert does, the overlay answers QoS (qos, on by default): once the sink says frames
// reach it late, a frame already late is not drawn but dropped; qos=false draws every frame.
TEST(SkeletonOverlay, AnswersQosByDroppingLateFrames)
{
  const GstVideoInfo info = padded_info(GST_VIDEO_FORMAT_BGRx);
  const cv::Mat scene = make_background(cv::Size(kW, kH), 5);
  for (const bool qos : {true, false}) {
    SCOPED_TRACE(qos ? "qos=true (default)" : "qos=false");
    GstHarness *h = overlay_harness(qos ? "" : "qos=false", info);
    auto push = [&](int i) {
      GstBuffer *in = buffer_of(scene, info);
      GST_BUFFER_PTS(in) = i * GST_SECOND / 10;
      GST_BUFFER_DURATION(in) = GST_SECOND / 10;
      EXPECT_EQ(gst_harness_push(h, in), GST_FLOW_OK);
    };
    push(0);
    ASSERT_TRUE(gst_harness_push_upstream_event(
        h, gst_event_new_qos(GST_QOS_TYPE_UNDERFLOW, 1.5, GST_MSECOND * 250, 0)));
    push(1); // 0.1 s: before 0.25 s, late
    push(3);
    EXPECT_EQ(gst_harness_buffers_received(h), qos ? 2u : 3u);
    gst_harness_teardown(h);
  }
}

TEST(SkeletonOverlay, WithoutMetasFramesPassUnchangedWithOneWarning)
{
  const GstVideoInfo info = padded_info(GST_VIDEO_FORMAT_NV12);
  GstHarness *h = overlay_harness("model-only=true view=top show-timeline=true", info);
  GstBus *bus = gst_bus_new();
  gst_element_set_bus(h->element, bus);
  for (int i = 0; i < 12; ++i) {
    GstBuffer *in = buffer_of(make_background(cv::Size(kW, kH), 5 + i), info);
    GstBuffer *copy = gst_buffer_copy_deep(in);
    GstBuffer *out = gst_harness_push_and_pull(h, in);
    ASSERT_NE(out, nullptr);
    GstMapInfo a, b;
    gst_buffer_map(out, &a, GST_MAP_READ);
    gst_buffer_map(copy, &b, GST_MAP_READ);
    EXPECT_EQ(memcmp(a.data, b.data, MIN(a.size, b.size)), 0) << "frame " << i;
    gst_buffer_unmap(out, &a);
    gst_buffer_unmap(copy, &b);
    gst_buffer_unref(copy);
    gst_buffer_unref(out);
  }
  std::string debug;
  EXPECT_EQ(count_warnings(bus, debug), 1) << "one warning, not one per frame";
  EXPECT_NE(debug.find("humantrack"), std::string::npos) << debug;
  EXPECT_NE(debug.find("locomotiondecode"), std::string::npos) << debug;
  gst_element_set_bus(h->element, nullptr);
  gst_object_unref(bus);
  gst_harness_teardown(h);
}

TEST(SkeletonOverlay, SideViewDrawsOnlyInItsInset)
{
  const GstVideoInfo info = padded_info(GST_VIDEO_FORMAT_RGBA);
  GstHarness *h =
      overlay_harness("show-boxes=false show-labels=false show-skeleton=false view=side", info);
  const cv::Mat scene = make_background(cv::Size(kW, kH), 6);
  GstBuffer *in = buffer_of(scene, info);
  add_metas(in);
  const cv::Mat before = bgr_of(in, info);
  GstBuffer *out = gst_harness_push_and_pull(h, in);
  const cv::Mat after = bgr_of(out, info);
  const cv::Rect inset = locomotion::view_inset_rect(cv::Size(kW, kH));
  EXPECT_EQ(pixels_differing(before, after, inset, 0), 0) << "drew outside the inset";
  EXPECT_GT(pixels_differing(before, after, cv::Rect(), 0), inset.area() / 2)
      << "the inset has a background";
  // The person (1.65 m head, feet on the ground) stands upright in the inset: their colour
  // spans rows from near the ground line up.
  const locomotion::Rgb colour = locomotion::track_colour(int(kId));
  int top = kH, bottom = -1;
  for (int y = inset.y; y < inset.br().y; ++y)
    for (int x = inset.x; x < inset.br().x; ++x)
      if (colour_distance(after.at<cv::Vec3b>(y, x), colour) < 45)
        top = std::min(top, y), bottom = std::max(bottom, y);
  EXPECT_GT(bottom - top, inset.height / 4) << "a standing figure is tall in the side view";
  gst_buffer_unref(out);
  gst_harness_teardown(h);
}

TEST(SkeletonOverlay, TimelineDrawsOnlyInItsStrip)
{
  const GstVideoInfo info = padded_info(GST_VIDEO_FORMAT_BGRx);
  GstHarness *h =
      overlay_harness("show-boxes=false show-labels=false show-skeleton=false show-timeline=true "
                      "timeline-frames=20",
                      info);
  const cv::Mat scene = make_background(cv::Size(kW, kH), 7);
  cv::Mat before, after;
  for (int i = 0; i < 25; ++i) {
    GstBuffer *in = buffer_of(scene, info);
    GstLocoTrack t = known_track();
    GstLocoState s = known_state();
    s.phase = guint(i % 16);
    s.state = s.phase;
    gst_buffer_add_loco_track_meta(in, &t, 1);
    gst_buffer_add_loco_state_meta(in, &s, 1);
    before = bgr_of(in, info);
    GstBuffer *out = gst_harness_push_and_pull(h, in);
    after = bgr_of(out, info);
    gst_buffer_unref(out);
  }
  const cv::Rect strip =
      locomotion::timeline_area(cv::Size(kW, kH), 1, locomotion::overlay_style(kH));
  ASSERT_FALSE(strip.empty());
  EXPECT_EQ(pixels_differing(before, after, strip, 0), 0) << "drew outside the strip";
  const locomotion::Rgb colour = locomotion::track_colour(int(kId));
  int coloured = 0;
  for (int y = strip.y; y < strip.br().y; ++y)
    for (int x = strip.x; x < strip.br().x; ++x)
      coloured += colour_distance(after.at<cv::Vec3b>(y, x), colour) < 45;
  EXPECT_GT(coloured, 60) << "the state curve shows in the track colour";
  gst_harness_teardown(h);
}

TEST(SkeletonOverlay, ModelOnlyDrawsOnADarkBackground)
{
  const GstVideoInfo info = padded_info(GST_VIDEO_FORMAT_I420);
  GstHarness *h = overlay_harness("model-only=true line-width=3", info);
  GstBuffer *in = buffer_of(make_background(cv::Size(kW, kH), 8), info);
  add_metas(in);
  GstBuffer *out = gst_harness_push_and_pull(h, in);
  const cv::Mat after = bgr_of(out, info);
  // Far from the person: the plain dark background everywhere, no video left.
  for (int y = 0; y < kH; y += 7)
    for (int x = 0; x < 80; x += 5) {
      const cv::Vec3b p = after.at<cv::Vec3b>(y, x);
      EXPECT_LT(std::max({p[0], p[1], p[2]}), 45) << "at " << x << "," << y;
    }
  // The skeleton still shows (the spine's midpoint).
  const GstLocoState s = known_state();
  const float mx =
      0.5f * (s.joints2d[GST_LOCO_JOINT_HIPS][0] + s.joints2d[GST_LOCO_JOINT_SPINE][0]);
  const float my =
      0.5f * (s.joints2d[GST_LOCO_JOINT_HIPS][1] + s.joints2d[GST_LOCO_JOINT_SPINE][1]);
  EXPECT_LT(colour_distance(after.at<cv::Vec3b>(cvRound(my), cvRound(mx)),
                            locomotion::track_colour(int(kId))),
            45);
  gst_buffer_unref(out);
  gst_harness_teardown(h);
}

TEST(SkeletonOverlay, MaskTintStaysOnTheForeground)
{
  const GstVideoInfo info = padded_info(GST_VIDEO_FORMAT_BGRx);
  GstHarness *h = overlay_harness(
      "show-boxes=false show-labels=false show-skeleton=false show-mask=true", info);
  const cv::Mat scene = make_background(cv::Size(kW, kH), 9);
  GstBuffer *in = buffer_of(scene, info);
  add_metas(in);
  // A half-resolution mask with a foreground rectangle (frame 100..160 × 60..140).
  const int mw = kW / 2, mh = kH / 2;
  GstBuffer *mask = gst_buffer_new_allocate(nullptr, mw * mh, nullptr);
  GstMapInfo map;
  gst_buffer_map(mask, &map, GST_MAP_WRITE);
  cv::Mat m(mh, mw, CV_8UC1, map.data);
  m.setTo(0);
  m(cv::Rect(50, 30, 30, 40)).setTo(255);
  gst_buffer_unmap(mask, &map);
  gst_buffer_add_loco_mask_meta(in, mask, mw, mh, mw, kW, kH);
  gst_buffer_unref(mask);
  const cv::Mat before = bgr_of(in, info);
  GstBuffer *out = gst_harness_push_and_pull(h, in);
  const cv::Mat after = bgr_of(out, info);
  const cv::Rect fg(100, 60, 60, 80);
  EXPECT_EQ(pixels_differing(before, after, fg, 0), 0);
  EXPECT_GT(pixels_differing(before, after, cv::Rect(), 0), fg.area() * 9 / 10);
  gst_buffer_unref(out);
  gst_harness_teardown(h);
}

TEST(SkeletonOverlay, GeneratedSceneSkeletonSitsOnTheTrueJoints)
{
  REQUIRE_MOCAP();
  const char *source = std::getenv("LOCOMOTION_SOURCE_DIR");
  locomotion::Scene scene =
      locomotion::load_scene((fs::path(source) / "tests" / "scenes" / "walk_small.json").string());
  scene.duration = 1.2; // 30 frames are plenty
  char tmpl[] = "/tmp/skeletonoverlay-XXXXXX";
  ASSERT_NE(mkdtemp(tmpl), nullptr);
  const locomotion::RenderReport report = locomotion::render_scene(scene, tmpl);
  const std::vector<locomotion::TruthFrame> truth = locomotion::read_truth(report.truth);
  cv::VideoCapture video(report.video);
  ASSERT_TRUE(video.isOpened()) << report.video;

  GstVideoInfo info;
  gst_video_info_set_format(&info, GST_VIDEO_FORMAT_BGR, scene.camera.image_size().width,
                            scene.camera.image_size().height);
  info.fps_n = 25;
  info.fps_d = 1;
  GstHarness *h = gst_harness_new_parse("skeletonoverlay show-boxes=false show-labels=false");
  GstCaps *caps = gst_video_info_to_caps(&info);
  gst_harness_set_src_caps(h, caps);
  int checked = 0, near_joint = 0, near_joint_before = 0;
  cv::Mat frame;
  for (size_t f = 0; f < truth.size() && video.read(frame); ++f) {
    if (f % 6 != 0 || truth[f].tracks.empty())
      continue;
    const locomotion::TruthTrack &t = truth[f].tracks[0];
    GstLocoState s{};
    s.tracking_id = guint(t.id);
    s.mode = GstLocoMode(int(t.mode));
    s.phase = guint(t.phase);
    s.state = guint(t.state);
    s.confidence = 1.0f;
    for (int j = 0; j < GST_LOCO_N_JOINTS; ++j) {
      s.joints2d[j][0] = float(t.joints2d[size_t(j)].x);
      s.joints2d[j][1] = float(t.joints2d[size_t(j)].y);
    }
    GstBuffer *in = buffer_from_bgr(frame, info, int(f));
    gst_buffer_add_loco_state_meta(in, &s, 1);
    GstBuffer *out = gst_harness_push_and_pull(h, in);
    GstMapInfo map;
    gst_buffer_map(out, &map, GST_MAP_READ);
    const cv::Mat after(frame.rows, frame.cols, CV_8UC3, map.data,
                        size_t(GST_VIDEO_INFO_PLANE_STRIDE(&info, 0)));
    const locomotion::Rgb colour = locomotion::track_colour(t.id);
    const cv::Rect image(0, 0, frame.cols, frame.rows);
    for (const cv::Point2d &j : t.joints2d) {
      const cv::Point c(cvRound(j.x), cvRound(j.y));
      if (!image.contains(c))
        continue;
      ++checked;
      auto has_colour = [&](const cv::Mat &img) {
        for (int dy = -2; dy <= 2; ++dy)
          for (int dx = -2; dx <= 2; ++dx) {
            const cv::Point q = c + cv::Point(dx, dy);
            if (image.contains(q) && colour_distance(img.at<cv::Vec3b>(q), colour) < 45)
              return true;
          }
        return false;
      };
      near_joint += has_colour(after);
      near_joint_before += has_colour(frame);
    }
    gst_buffer_unmap(out, &map);
    gst_buffer_unref(out);
  }
  RecordProperty("joints_checked", checked);
  RecordProperty("joints_with_skeleton_colour", near_joint);
  RecordProperty("joints_with_that_colour_before", near_joint_before);
  EXPECT_GT(checked, 50);
  EXPECT_EQ(near_joint, checked) << "every true joint has the skeleton's colour next to it";
  EXPECT_LT(near_joint_before, checked / 4) << "the video itself does not carry that colour";
  gst_harness_teardown(h);
  fs::remove_all(tmpl);
}

TEST(SkeletonOverlay, FlowArrowsStayNearTheirField)
{
  const GstVideoInfo info = padded_info(GST_VIDEO_FORMAT_BGRx);
  GstHarness *h = overlay_harness(
      "show-boxes=false show-labels=false show-skeleton=false show-flow=true", info);
  GstBuffer *in = buffer_of(make_background(cv::Size(kW, kH), 10), info);
  add_metas(in);
  // A 20 × 20 grid every 2 px from (60, 60), all moving 2 px right.
  GstLocoFlowField f{};
  f.tracking_id = kId;
  f.x = 60;
  f.y = 60;
  f.step_x = f.step_y = 2;
  f.cols = f.rows = 20;
  f.vectors_offset = 0;
  f.valid_offset = 400 * 2 * sizeof(gfloat);
  GstBuffer *data =
      gst_buffer_new_allocate(nullptr, gst_loco_flow_field_data_size(20, 20), nullptr);
  GstMapInfo map;
  gst_buffer_map(data, &map, GST_MAP_WRITE);
  gfloat *v = reinterpret_cast<gfloat *>(map.data);
  for (int i = 0; i < 400; ++i)
    v[2 * i] = 2, v[2 * i + 1] = 0;
  memset(map.data + f.valid_offset, 1, 400);
  gst_buffer_unmap(data, &map);
  gst_buffer_add_loco_flow_meta(in, &f, 1, data);
  gst_buffer_unref(data);
  const cv::Mat before = bgr_of(in, info);
  GstBuffer *out = gst_harness_push_and_pull(h, in);
  const cv::Mat after = bgr_of(out, info);
  // Arrows run from 8 px left of each sample to the sample: (52..98, 60..98) plus the stroke.
  const cv::Rect near_field(52 - 3, 60 - 3, 47 + 6, 39 + 6);
  EXPECT_EQ(pixels_differing(before, after, near_field, 0), 0);
  EXPECT_GT(pixels_differing(before, after, cv::Rect(), 0), 100);
  gst_buffer_unref(out);
  gst_harness_teardown(h);
}

TEST(SkeletonOverlay, FlushStartsTheTimelineAfresh)
{
  const GstVideoInfo info = padded_info(GST_VIDEO_FORMAT_BGRx);
  GstHarness *h = overlay_harness(
      "show-boxes=false show-labels=false show-skeleton=false show-timeline=true line-width=3",
      info);
  const cv::Mat scene = make_background(cv::Size(kW, kH), 11);
  const cv::Rect strip =
      locomotion::timeline_area(cv::Size(kW, kH), 1, locomotion::overlay_style(kH));
  const locomotion::Rgb colour = locomotion::track_colour(int(kId));
  auto push = [&]() {
    GstBuffer *in = buffer_of(scene, info);
    add_metas(in);
    GstBuffer *out = gst_harness_push_and_pull(h, in);
    const cv::Mat after = bgr_of(out, info);
    gst_buffer_unref(out);
    int coloured = 0;
    for (int y = strip.y; y < strip.br().y; ++y)
      for (int x = strip.x; x < strip.br().x; ++x)
        coloured += colour_distance(after.at<cv::Vec3b>(y, x), colour) < 45;
    return coloured;
  };
  int long_history = 0;
  for (int i = 0; i < 60; ++i)
    long_history = push();
  EXPECT_TRUE(gst_harness_push_event(h, gst_event_new_flush_start()));
  EXPECT_TRUE(gst_harness_push_event(h, gst_event_new_flush_stop(TRUE)));
  GstSegment segment;
  gst_segment_init(&segment, GST_FORMAT_TIME);
  EXPECT_TRUE(gst_harness_push_event(h, gst_event_new_segment(&segment)));
  const int one_frame = push();
  // 60 frames of a flat line against the one frame after the flush (the id text is in both).
  EXPECT_GT(long_history, one_frame + 300);
  RecordProperty("strip_pixels_60_frames", long_history);
  RecordProperty("strip_pixels_after_flush", one_frame);
  gst_harness_teardown(h);
}

TEST(SkeletonOverlay, AStateOutOfRangeIsAClearError)
{
  const GstVideoInfo info = padded_info(GST_VIDEO_FORMAT_BGRx);
  GstHarness *h = overlay_harness("", info);
  GstBus *bus = gst_bus_new();
  gst_element_set_bus(h->element, bus);
  GstBuffer *in = buffer_of(make_background(cv::Size(kW, kH), 12), info);
  GstLocoState s = known_state();
  s.state = 40;
  gst_buffer_add_loco_state_meta(in, &s, 1);
  EXPECT_EQ(gst_harness_push(h, in), GST_FLOW_ERROR);
  GstMessage *m = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR);
  ASSERT_NE(m, nullptr);
  GError *err = nullptr;
  gchar *dbg = nullptr;
  gst_message_parse_error(m, &err, &dbg);
  const std::string debug = dbg ? dbg : "";
  EXPECT_NE(debug.find("track 5"), std::string::npos) << debug;
  EXPECT_NE(debug.find("state 40"), std::string::npos) << debug;
  g_error_free(err);
  g_free(dbg);
  gst_message_unref(m);
  gst_element_set_bus(h->element, nullptr);
  gst_object_unref(bus);
  gst_harness_teardown(h);
}
