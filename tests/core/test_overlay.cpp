// SPDX-License-Identifier: LGPL-2.1-or-later
// The overlay's drawing code: canvases over BGR, I420 and NV12 planes checked by converting back
// with OpenCV's own YUV decoder, label placement, track colours, the side/top view geometry and
// the state timeline.
#include "locomotion/overlay.hpp"
#include "locomotion/overlay_canvas.hpp"
#include "locomotion/overlay_timeline.hpp"
#include "locomotion/overlay_view.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

using namespace locomotion;

namespace
{

constexpr int kW = 160, kH = 120;
const Rgb kRed{255, 0, 0};
const cv::Vec3b kGrayBgr(100, 100, 100);

// A horizontal red line 4 px thick along y = 60 from x = 20 to 140.
void draw_test_line(Canvas &c)
{
  c.line({20, 60}, {140, 60}, kRed, 4);
}

// On-line pixels red, far pixels untouched (a BGR picture of the result).
void expect_red_line_only(const cv::Mat &bgr, int tolerance_far)
{
  int red = 0, on = 0;
  for (int x = 30; x <= 130; x += 2) {
    const cv::Vec3b p = bgr.at<cv::Vec3b>(60, x);
    ++on;
    red += p[2] > 200 && p[1] < 60 && p[0] < 60;
  }
  EXPECT_EQ(red, on) << "pixels on the line are not red";
  int changed = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const bool near = y > 60 - 8 && y < 60 + 8 && x > 20 - 8 && x < 140 + 8;
      if (near)
        continue;
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      for (int k = 0; k < 3; ++k)
        changed += std::abs(int(p[k]) - int(kGrayBgr[k])) > tolerance_far;
    }
  EXPECT_EQ(changed, 0) << "pixels far from the line changed";
}

// A gray frame in I420 inside padded-stride planes (each plane a ROI of a wider image).
struct I420Frame {
  cv::Mat y_store, u_store, v_store, y, u, v;
  I420Frame()
  {
    cv::Mat bgr(kH, kW, CV_8UC3, cv::Scalar(kGrayBgr));
    cv::Mat yuv;
    cv::cvtColor(bgr, yuv, cv::COLOR_BGR2YUV_I420);
    y_store = cv::Mat::zeros(kH, kW + 24, CV_8UC1);
    u_store = cv::Mat::zeros(kH / 2, kW / 2 + 12, CV_8UC1);
    v_store = cv::Mat::zeros(kH / 2, kW / 2 + 12, CV_8UC1);
    y = y_store(cv::Rect(0, 0, kW, kH));
    u = u_store(cv::Rect(0, 0, kW / 2, kH / 2));
    v = v_store(cv::Rect(0, 0, kW / 2, kH / 2));
    yuv.rowRange(0, kH).copyTo(y);
    // OpenCV's I420 layout: U then V, each W/2 × H/2 bytes, after the Y rows.
    yuv.rowRange(kH, kH + kH / 4).reshape(1, kH / 2).copyTo(u);
    yuv.rowRange(kH + kH / 4, kH * 3 / 2).reshape(1, kH / 2).copyTo(v);
  }
  cv::Mat to_bgr() const
  {
    cv::Mat packed(kH * 3 / 2, kW, CV_8UC1);
    y.copyTo(packed.rowRange(0, kH));
    u.clone().reshape(1, kH / 4).copyTo(packed.rowRange(kH, kH + kH / 4));
    v.clone().reshape(1, kH / 4).copyTo(packed.rowRange(kH + kH / 4, kH * 3 / 2));
    cv::Mat bgr;
    cv::cvtColor(packed, bgr, cv::COLOR_YUV2BGR_I420);
    return bgr;
  }
};

// A stick figure 80 px tall standing with its feet at (x, y).
OverlayPerson stick_figure(int id, float x, float y)
{
  OverlayPerson p;
  p.id = id;
  p.has_box = true;
  p.box = {x - 20, y - 80, 40, 80};
  p.has_pose = true;
  auto set = [&](Joint j, float dx, float dy) { p.joints2d[size_t(j)] = {x + dx, y - dy}; };
  set(Joint::Hips, 0, 42);
  set(Joint::Spine, 0, 54);
  set(Joint::Neck, 0, 66);
  set(Joint::Head, 0, 76);
  set(Joint::LShoulder, -8, 64);
  set(Joint::LElbow, -12, 52);
  set(Joint::LWrist, -14, 40);
  set(Joint::RShoulder, 8, 64);
  set(Joint::RElbow, 12, 52);
  set(Joint::RWrist, 14, 40);
  set(Joint::LHip, -5, 42);
  set(Joint::LKnee, -7, 22);
  set(Joint::LAnkle, -8, 2);
  set(Joint::LToe, -12, 0);
  set(Joint::RHip, 5, 42);
  set(Joint::RKnee, 7, 22);
  set(Joint::RAnkle, 8, 2);
  set(Joint::RToe, 12, 0);
  return p;
}

// A 3D person 1.7 m tall standing at ground point (gx, gy).
OverlayPerson person_3d(int id, float gx, float gy)
{
  OverlayPerson p;
  p.id = id;
  p.has_pose = true;
  for (int j = 0; j < kJointCount; ++j)
    p.joints3d[size_t(j)] = {gx, gy, 0.9f};
  p.joints3d[size_t(Joint::Head)] = {gx, gy, 1.7f};
  p.joints3d[size_t(Joint::Neck)] = {gx, gy, 1.5f};
  p.joints3d[size_t(Joint::LAnkle)] = {gx - 0.1f, gy, 0.08f};
  p.joints3d[size_t(Joint::RAnkle)] = {gx + 0.1f, gy, 0.08f};
  p.joints3d[size_t(Joint::LToe)] = {gx - 0.1f, gy + 0.15f, 0.0f};
  p.joints3d[size_t(Joint::RToe)] = {gx + 0.1f, gy + 0.15f, 0.0f};
  return p;
}

double distance(const Rgb &a, const Rgb &b)
{
  return std::sqrt((a.r - b.r) * (a.r - b.r) + (a.g - b.g) * (a.g - b.g) +
                   (a.b - b.b) * (a.b - b.b));
}

} // namespace

TEST(OverlayCanvas, RedLineOnBgrIsRedAndNothingElseChanges)
{
  cv::Mat store(kH, kW + 10, CV_8UC3, cv::Scalar(kGrayBgr));
  cv::Mat bgr = store(cv::Rect(0, 0, kW, kH)); // padded stride
  Canvas c = Canvas::bgr(bgr);
  draw_test_line(c);
  expect_red_line_only(bgr, 0);
  // The padding past the frame's width is never touched.
  EXPECT_EQ(cv::countNonZero(store.colRange(kW, kW + 10).reshape(1) != 100), 0);
}

TEST(OverlayCanvas, RgbaOrderIsSwappedAndAlphaOpaque)
{
  cv::Mat rgba(kH, kW, CV_8UC4, cv::Scalar(100, 100, 100, 0));
  Canvas c = Canvas::rgb(rgba);
  draw_test_line(c);
  const cv::Vec4b p = rgba.at<cv::Vec4b>(60, 80);
  EXPECT_GT(p[0], 200); // R first
  EXPECT_LT(p[2], 60);
  EXPECT_EQ(p[3], 255);
}

TEST(OverlayCanvas, YcbcrMatchesOpenCvBt601)
{
  // OpenCV's I420 encoder is BT.601 limited range: our default encoding must agree with it.
  for (const Rgb &c : {Rgb{255, 0, 0}, Rgb{0, 255, 0}, Rgb{0, 0, 255}, Rgb{200, 120, 40}}) {
    cv::Mat bgr(2, 2, CV_8UC3, cv::Scalar(c.b, c.g, c.r)), yuv;
    cv::cvtColor(bgr, yuv, cv::COLOR_BGR2YUV_I420);
    const cv::Vec3d ours = rgb_to_ycbcr(c, YuvEncoding{});
    EXPECT_NEAR(ours[0], yuv.at<uchar>(0, 0), 1.0);
    EXPECT_NEAR(ours[1], yuv.at<uchar>(2, 0), 1.0);
    EXPECT_NEAR(ours[2], yuv.at<uchar>(2, 1), 1.0);
  }
  // Full range white and black hit the ends; BT.709 weights differ from BT.601.
  EXPECT_NEAR(rgb_to_ycbcr({255, 255, 255}, {0.2126, 0.0722, true})[0], 255.0, 1e-9);
  EXPECT_NEAR(rgb_to_ycbcr({0, 0, 0}, {0.2126, 0.0722, false})[0], 16.0, 1e-9);
  EXPECT_GT(std::abs(rgb_to_ycbcr(kRed, {0.2126, 0.0722, false})[0] -
                     rgb_to_ycbcr(kRed, YuvEncoding{})[0]),
            10.0);
}

TEST(OverlayCanvas, RedLineOnI420PlanesDecodesRed)
{
  I420Frame f;
  Canvas c = Canvas::yuv420_planar(f.y, f.u, f.v);
  draw_test_line(c);
  expect_red_line_only(f.to_bgr(), 2);
  EXPECT_EQ(cv::countNonZero(f.y_store.colRange(kW, kW + 24)), 0) << "wrote past the Y width";
}

TEST(OverlayCanvas, RedLineOnNv12PlanesDecodesRed)
{
  I420Frame planar;
  cv::Mat uv_store(kH / 2, kW / 2 + 8, CV_8UC2, cv::Scalar(0, 0));
  cv::Mat uv = uv_store(cv::Rect(0, 0, kW / 2, kH / 2));
  cv::Mat uv_planes[2] = {planar.u.clone(), planar.v.clone()};
  cv::merge(uv_planes, 2, uv);
  cv::Mat y = planar.y;
  Canvas c = Canvas::yuv420_semi_planar(y, uv);
  draw_test_line(c);
  cv::Mat packed(kH * 3 / 2, kW, CV_8UC1);
  y.copyTo(packed.rowRange(0, kH));
  uv.clone().reshape(1, kH / 2).copyTo(packed.rowRange(kH, kH * 3 / 2));
  cv::Mat bgr;
  cv::cvtColor(packed, bgr, cv::COLOR_YUV2BGR_NV12);
  expect_red_line_only(bgr, 2);
}

TEST(OverlayCanvas, RejectsPlanesThatAreNotA420Frame)
{
  cv::Mat y(kH, kW, CV_8UC1), u(kH, kW, CV_8UC1), v(kH / 2, kW / 2, CV_8UC1);
  EXPECT_THROW(Canvas::yuv420_planar(y, u, v), std::invalid_argument);
  EXPECT_THROW(Canvas::bgr(y), std::invalid_argument);
  cv::Mat uv1(kH / 2, kW / 2, CV_8UC1);
  EXPECT_THROW(Canvas::yuv420_semi_planar(y, uv1), std::invalid_argument);
  cv::Mat bgr(kH, kW, CV_8UC3);
  Canvas c = Canvas::bgr(bgr);
  TintScratch s;
  EXPECT_THROW(c.tint(cv::Mat(), 200, kRed, 0.5, s), std::invalid_argument);
}

TEST(OverlayCanvas, TintFollowsACoarserMask)
{
  cv::Mat bgr(kH, kW, CV_8UC3, cv::Scalar(kGrayBgr));
  Canvas c = Canvas::bgr(bgr);
  // A quarter-resolution mask with foreground in its left half, shadow (127) on the right.
  cv::Mat mask(kH / 4, kW / 4, CV_8UC1, cv::Scalar(0));
  mask(cv::Rect(0, 0, kW / 8, kH / 4)).setTo(255);
  mask(cv::Rect(kW / 8, 0, kW / 8, kH / 4)).setTo(127);
  TintScratch s;
  c.tint(mask, 200, {0, 0, 255}, 0.5, s);
  // Half-way from gray 100 to blue 255 in the blue channel, halved elsewhere.
  const cv::Vec3b in = bgr.at<cv::Vec3b>(kH / 2, kW / 4);
  EXPECT_NEAR(in[0], 178, 1);
  EXPECT_NEAR(in[2], 50, 1);
  EXPECT_EQ(bgr.at<cv::Vec3b>(kH / 2, kW * 3 / 4), kGrayBgr);
}

TEST(OverlayStyleTest, SizesGrowWithTheFrame)
{
  const OverlayStyle small = overlay_style(240), hd = overlay_style(1080);
  EXPECT_EQ(small.line_width, 1.0);
  EXPECT_EQ(hd.line_width, 4.0);
  EXPECT_GT(hd.text_height, 3 * small.text_height);
  // The font scale really gives text of that height (OpenCV measures it).
  int baseline = 0;
  const cv::Size t =
      cv::getTextSize("W9", cv::FONT_HERSHEY_SIMPLEX, hd.font_scale, hd.font_thickness, &baseline);
  EXPECT_NEAR(t.height, hd.text_height, 2);
  EXPECT_EQ(overlay_style(480, 3).line_width, 3.0);
  EXPECT_THROW(overlay_style(0), std::invalid_argument);
}

TEST(OverlayLabel, SaysIdModePhaseAndConfidence)
{
  OverlayPerson p;
  p.id = 3;
  std::string s;
  overlay_label(p, s);
  EXPECT_EQ(s, "3");
  p.has_state = true;
  p.mode = Mode::Walk;
  p.phase = 8;
  p.state = 8;
  p.confidence = 0.874;
  overlay_label(p, s);
  EXPECT_EQ(s, "3 walk W9 0.87");
  p.mode = Mode::Run;
  p.phase = 1;
  overlay_label(p, s);
  EXPECT_EQ(s, "3 run R2 0.87");
  p.cadence = 161.6; // steps per minute, once the decoder knows it
  overlay_label(p, s);
  EXPECT_EQ(s, "3 run R2 0.87 162/min");
  p.mode = Mode::Stand;
  p.confidence = 0.95;
  overlay_label(p, s);
  EXPECT_EQ(s, "3 stand 0.95");
}

TEST(OverlayLabel, StaysInsideTheImageForBoxesAtTheBorders)
{
  const cv::Size frame(320, 240);
  const cv::Rect image(0, 0, frame.width, frame.height);
  const cv::Size text(90, 12);
  const std::vector<cv::Rect2f> boxes = {
      {0, 0, 40, 80},     {300, 0, 40, 80},  {-30, -20, 50, 100},      {290, 200, 60, 90},
      {-10, 230, 30, 30}, {150, 2, 20, 200}, {-500, -500, 2000, 2000}, {100, 100, 40, 80}};
  for (const cv::Rect2f &b : boxes) {
    const cv::Rect r = label_rect(b, text, 4, frame, 3);
    EXPECT_EQ(r & image, r) << "label of box " << b << " at " << r;
    EXPECT_EQ(r.width, 96);
    EXPECT_EQ(r.height, 22);
  }
  // With room above, the label sits right on top of the box.
  const cv::Rect r = label_rect({100, 100, 40, 80}, text, 4, frame, 3);
  EXPECT_EQ(r.br().y, 100);
  EXPECT_EQ(r.x, 100);
}

TEST(OverlayColour, StablePerIdAndDistinctForConsecutiveIds)
{
  for (int id = 0; id < 200; ++id) {
    const Rgb a = track_colour(id), b = track_colour(id);
    EXPECT_EQ(a.r, b.r);
    EXPECT_EQ(a.g, b.g);
    EXPECT_EQ(a.b, b.b);
    EXPECT_GT(distance(track_colour(id), track_colour(id + 1)), 120.0) << "ids " << id;
    // Bright enough that the label text (black or white) and the skeleton show on video.
    EXPECT_GE(std::max({a.r, a.g, a.b}), 250.0);
  }
}

TEST(OverlayDraw, SkeletonCoversBoneMidpointsInTheTrackColour)
{
  cv::Mat bgr(kH, kW, CV_8UC3, cv::Scalar(kGrayBgr));
  Canvas c = Canvas::bgr(bgr);
  const OverlayPerson p = stick_figure(5, 80, 110);
  draw_skeleton(c, p, overlay_style(kH));
  const Rgb colour = track_colour(5);
  for (const auto &[a, b] : skeleton_bones()) {
    const cv::Point2f m = (p.joints2d[size_t(a)] + p.joints2d[size_t(b)]) * 0.5f;
    const cv::Vec3b px = bgr.at<cv::Vec3b>(cvRound(m.y), cvRound(m.x));
    EXPECT_LT(distance({double(px[2]), double(px[1]), double(px[0])}, colour), 30.0)
        << joint_name(a) << "-" << joint_name(b);
  }
  EXPECT_EQ(bgr.at<cv::Vec3b>(10, 10), kGrayBgr);
  EXPECT_EQ(bgr.at<cv::Vec3b>(60, 140), kGrayBgr);
}

TEST(OverlayDraw, NonFiniteJointsAreSkippedNotDrawn)
{
  cv::Mat bgr(kH, kW, CV_8UC3, cv::Scalar(kGrayBgr));
  Canvas c = Canvas::bgr(bgr);
  OverlayPerson p = stick_figure(2, 80, 110);
  for (auto &j : p.joints2d)
    j = {std::nanf(""), 1e30f};
  draw_skeleton(c, p, overlay_style(kH));
  EXPECT_EQ(cv::countNonZero(bgr.reshape(1) != 100), 0);
}

TEST(OverlayView, SideViewPutsTheHeadAboveTheFeet)
{
  const std::vector<OverlayPerson> people = {person_3d(1, 2.0f, 5.0f), person_3d(2, 4.5f, 7.0f)};
  const cv::Rect inset(200, 0, 100, 80);
  const ViewProjection v = fit_view(OverlayView::Side, people, inset);
  for (const OverlayPerson &p : people) {
    const cv::Point2f head = v.project(p.joints3d[size_t(Joint::Head)]);
    const cv::Point2f foot = v.project(p.joints3d[size_t(Joint::LToe)]);
    EXPECT_LT(head.y, foot.y - 10) << "head must be above the feet";
    // 1.7 m tall at the fitted scale.
    EXPECT_NEAR(foot.y - head.y, 1.7 * v.scale, 0.01);
    for (const cv::Point3f &j : p.joints3d)
      EXPECT_TRUE(cv::Rect2f(inset).contains(v.project(j)));
  }
  // The ground is in view and the extent is whole metres with a margin.
  EXPECT_LE(v.lo.y, 0.0);
  EXPECT_LE(v.lo.x, 2.0 - 0.5);
  EXPECT_GE(v.hi.x, 4.5 + 0.5);
  EXPECT_EQ(v.lo.x, std::floor(v.lo.x));
}

TEST(OverlayView, TopViewPutsPeopleWhereTheyStand)
{
  const OverlayPerson a = person_3d(1, 1.0f, 2.0f), b = person_3d(2, 4.0f, 2.0f),
                      c = person_3d(3, 1.0f, 5.0f);
  const cv::Rect inset(0, 0, 120, 120);
  const ViewProjection v = fit_view(OverlayView::Top, {a, b, c}, inset);
  const cv::Point2f pa = v.project(a.joints3d[size_t(Joint::Hips)]);
  const cv::Point2f pb = v.project(b.joints3d[size_t(Joint::Hips)]);
  const cv::Point2f pc = v.project(c.joints3d[size_t(Joint::Hips)]);
  // 3 m apart along X: 3 m × scale to the right; 3 m along +Y: up the inset.
  EXPECT_NEAR(pb.x - pa.x, 3.0 * v.scale, 1e-3);
  EXPECT_NEAR(pb.y, pa.y, 1e-3);
  EXPECT_NEAR(pa.y - pc.y, 3.0 * v.scale, 1e-3);
  EXPECT_NEAR(pc.x, pa.x, 1e-3);
  // The pixel of a person is the inset mapping of their ground position.
  EXPECT_NEAR(pa.x, inset.x + v.offset.x + (1.0 - v.lo.x) * v.scale, 1e-3);
  EXPECT_NEAR(pa.y, inset.y + inset.height - v.offset.y - (2.0 - v.lo.y) * v.scale, 1e-3);
  EXPECT_THROW(fit_view(OverlayView::Top, {a}, cv::Rect()), std::invalid_argument);
}

TEST(OverlayView, DrawsOnlyInsideTheInset)
{
  cv::Mat bgr(240, 320, CV_8UC3, cv::Scalar(kGrayBgr));
  Canvas c = Canvas::bgr(bgr);
  const std::vector<OverlayPerson> people = {person_3d(1, 2.0f, 5.0f)};
  const cv::Rect inset = view_inset_rect(bgr.size());
  EXPECT_EQ(inset, cv::Rect(214, 0, 106, 80));
  draw_view(c, fit_view(OverlayView::Side, people, inset), people, overlay_style(240));
  cv::Mat outside = bgr.clone();
  outside(inset).setTo(cv::Scalar(kGrayBgr));
  EXPECT_EQ(cv::countNonZero(outside.reshape(1) != 100), 0);
  // The person shows inside in the track colour.
  const Rgb colour = track_colour(1);
  int coloured = 0;
  for (int y = inset.y; y < inset.br().y; ++y)
    for (int x = inset.x; x < inset.br().x; ++x) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      coloured += distance({double(p[2]), double(p[1]), double(p[0])}, colour) < 40;
    }
  EXPECT_GT(coloured, 20);
}

TEST(OverlayTimeline, KeepsTheLastFramesOfTracksPresent)
{
  StateTimeline t(5);
  for (int f = 0; f < 8; ++f)
    t.push_frame({7, 9}, {f, f == 3 ? -1 : 32});
  ASSERT_EQ(t.tracks(), 2);
  EXPECT_EQ(t.track_id(0), 7);
  for (int age = 0; age < 5; ++age)
    EXPECT_EQ(t.state(0, age), 7 - age);
  EXPECT_EQ(t.state(0, 5), -1) << "older than the ring";
  EXPECT_EQ(t.state(1, 4), -1) << "frame 3 had no state";
  // Track 7 leaves: its history goes, track 9 keeps its place and history.
  t.push_frame({9}, {16});
  ASSERT_EQ(t.tracks(), 1);
  EXPECT_EQ(t.track_id(0), 9);
  EXPECT_EQ(t.state(0, 0), 16);
  EXPECT_EQ(t.state(0, 1), 32);
  // A new track starts empty.
  t.push_frame({9, 4}, {16, 1});
  EXPECT_EQ(t.state(1, 0), 1);
  EXPECT_EQ(t.state(1, 1), -1);
  EXPECT_THROW(t.push_frame({1}, {33}), std::invalid_argument);
  EXPECT_THROW(t.push_frame({1, 2}, {3}), std::invalid_argument);
  EXPECT_THROW(StateTimeline(1), std::invalid_argument);
  t.set_length(10);
  EXPECT_EQ(t.tracks(), 0);
}

TEST(OverlayTimeline, StripsDrawOnlyInTheirArea)
{
  cv::Mat bgr(240, 320, CV_8UC3, cv::Scalar(kGrayBgr));
  Canvas c = Canvas::bgr(bgr);
  StateTimeline t(50);
  for (int f = 0; f < 60; ++f)
    t.push_frame({1, 2}, {f % 16, 16 + f % 16});
  const OverlayStyle style = overlay_style(240);
  const cv::Rect area = timeline_area(bgr.size(), t.tracks(), style);
  EXPECT_EQ(area.height, 2 * timeline_strip_height(style));
  EXPECT_EQ(area.br().y, 240);
  std::string label;
  draw_timeline(c, t, style, label);
  cv::Mat outside = bgr.clone();
  outside(area).setTo(cv::Scalar(kGrayBgr));
  EXPECT_EQ(cv::countNonZero(outside.reshape(1) != 100), 0);
  // Each strip shows its track's colour.
  for (int i = 0; i < 2; ++i) {
    const Rgb colour = track_colour(t.track_id(i));
    const cv::Rect strip(area.x, area.y + i * timeline_strip_height(style), area.width,
                         timeline_strip_height(style));
    int coloured = 0;
    for (int y = strip.y; y < strip.br().y; ++y)
      for (int x = strip.x; x < strip.br().x; ++x) {
        const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
        coloured += distance({double(p[2]), double(p[1]), double(p[0])}, colour) < 40;
      }
    EXPECT_GT(coloured, 100) << "strip " << i;
  }
  // Too many tracks for a third of the frame: only those that fit are drawn.
  EXPECT_LE(timeline_area(bgr.size(), 50, style).height, 240 / 3);
}

TEST(OverlayDraw, FlowArrowsAreSubsampledAndInTheTrackColour)
{
  cv::Mat bgr(kH, kW, CV_8UC3, cv::Scalar(kGrayBgr));
  Canvas c = Canvas::bgr(bgr);
  const int cols = 20, rows = 20;
  std::vector<cv::Point2f> vectors(cols * rows, cv::Point2f(2, 0));
  std::vector<std::uint8_t> valid(cols * rows, 1);
  FlowGridView f;
  f.track_id = 4;
  f.origin = {40, 30};
  f.step = {2, 2};
  f.cols = cols;
  f.rows = rows;
  f.vectors = vectors.data();
  f.valid = valid.data();
  draw_flow(c, f, overlay_style(kH));
  // Arrows end at their samples and start 8 px (4 × 2) to the left: nothing right of the grid.
  int outside = 0, inside = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const bool any = bgr.at<cv::Vec3b>(y, x) != kGrayBgr;
      const bool in = x >= 40 - 8 - 3 && x <= 40 + 38 + 3 && y >= 30 - 3 && y <= 30 + 38 + 3;
      (in ? inside : outside) += any;
    }
  EXPECT_EQ(outside, 0);
  EXPECT_GT(inside, 50);
  f.step = {0, 2};
  EXPECT_THROW(draw_flow(c, f, overlay_style(kH)), std::invalid_argument);
}

// Garbage 3D joints (10^17 m) are ignored by the fit, and people spread over 2 km get a coarser
// grid instead of a line per metre; a few-pixel inset draws nothing.
TEST(OverlayView, FarOffJointsAndWideSpreadsStayCheap)
{
  OverlayPerson garbage = person_3d(1, 2.0f, 5.0f);
  garbage.joints3d[size_t(Joint::Head)] = cv::Point3f(1e17f, 0, 0);
  const cv::Rect inset(0, 0, 120, 120);
  const ViewProjection v = fit_view(OverlayView::Top, {garbage}, inset);
  EXPECT_LT(v.hi.x - v.lo.x, 10.0) << "the far-off head is not part of the view";

  const std::vector<OverlayPerson> spread = {person_3d(1, 0.0f, 0.0f), person_3d(2, 2000.0f, 0.0f)};
  const ViewProjection wide = fit_view(OverlayView::Top, spread, inset);
  EXPECT_GE(wide.hi.x - wide.lo.x, 2000.0);
  cv::Mat bgr(240, 320, CV_8UC3, cv::Scalar(kGrayBgr));
  Canvas c = Canvas::bgr(bgr);
  draw_view(c, wide, spread, overlay_style(240));
  // About 20 vertical grid lines, not 2000: along the rows that no horizontal grid line
  // crosses, few columns are grid-coloured.
  int fewest = inset.width;
  for (int y = 2; y < inset.height - 2; ++y) {
    int grid_columns = 0;
    for (int x = 1; x < inset.width - 1; ++x) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      grid_columns += p[0] > 40 && p[0] < 90 && std::abs(int(p[0]) - int(p[2])) < 30;
    }
    fewest = std::min(fewest, grid_columns);
  }
  EXPECT_LT(fewest, 50);

  cv::Mat tiny(6, 6, CV_8UC3, cv::Scalar(kGrayBgr));
  Canvas t = Canvas::bgr(tiny);
  draw_view(t, fit_view(OverlayView::Top, spread, cv::Rect(0, 0, 4, 4)), spread, overlay_style(6));
  EXPECT_EQ(cv::countNonZero(tiny.reshape(1) != 100), 0);
}
