// SPDX-License-Identifier: LGPL-2.1-or-later
// InPlaceMotion and the background subtractor's use of it, on synthetic frames whose moving
// parts are known exactly.
#include "locomotion/background.hpp"
#include "locomotion/in_place_motion.hpp"
#include "../common/test_images.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

using namespace locomotion;
using loco_test_images::make_background;

namespace
{

// The runner takes about a tenth of the frame (a quarter would read as the whole scene changing).
const cv::Size kSize(320, 240);

// A "treadmill runner" from frame 0, once a second at 25 fps: a dark body that bobs by 2 px
// twice a cycle and sways by 2 px once a cycle (as a runner's trunk does), two legs in antiphase
// whose feet sweep x in [60, 100], and an arm that swings beside the body.
cv::Mat runner_frame(const cv::Mat &bg, int f)
{
  cv::Mat frame = bg.clone();
  const double t = 2 * M_PI * f / 25.0;
  const int bob = int(std::lround(2 * std::sin(2 * t))), sway = int(std::lround(2 * std::cos(t)));
  cv::rectangle(frame, cv::Rect(72 + sway, 20 + bob, 16, 40), cv::Scalar(40, 40, 160), cv::FILLED);
  const cv::Point hip(80 + sway, 60 + bob);
  for (double sign : {1.0, -1.0})
    cv::line(frame, hip, cv::Point(int(std::lround(80 + sign * 20 * std::sin(t))), 100),
             cv::Scalar(30, 120, 30), 8);
  cv::line(frame, cv::Point(80 + sway, 28 + bob),
           cv::Point(int(std::lround(80 + sway + 14 * std::sin(t + M_PI))), 50 + bob),
           cv::Scalar(60, 80, 200), 5);
  return frame;
}

// The swept area of the leg, where every kept region must lie (with the closing's margin).
const cv::Rect kSwept(50, 12, 60, 100);

InPlaceParams finder()
{
  InPlaceParams p;
  p.min_frames = 25;
  p.time_constant_frames = 25;
  p.lag_frames = 3; // the default at 25 fps
  return p;
}

} // namespace

TEST(InPlaceMotion, KeepsAPlaceThatKeepsMoving)
{
  const cv::Mat bg = make_background(kSize);
  InPlaceMotion m(finder());
  int first = -1;
  for (int f = 0; f < 100; ++f) {
    m.update(runner_frame(bg, f));
    if (m.any() && first < 0)
      first = f;
  }
  ASSERT_TRUE(m.any());
  // Kept once it was active for min_frames (25) after the activity rose: within 2 s.
  EXPECT_GE(first, 25);
  EXPECT_LE(first, 50);
  const cv::Mat &r = m.region();
  ASSERT_EQ(r.size(), kSize);
  const int inside = cv::countNonZero(r(kSwept));
  EXPECT_EQ(inside, cv::countNonZero(r)) << "nothing kept outside the swept area";
  // The leg's sweep below the hip is filled: its triangle's middle row is mostly kept.
  EXPECT_GE(cv::countNonZero(r(cv::Rect(66, 80, 28, 1))), 24);
}

TEST(InPlaceMotion, APasserByIsNotKept)
{
  const cv::Mat bg = make_background(kSize);
  InPlaceMotion m(finder());
  for (int f = 0; f < 100; ++f) {
    cv::Mat frame = bg.clone();
    // 2 px per frame: a walker crossing the view in 80 frames.
    cv::rectangle(frame, cv::Rect(2 * f - 20, 30, 16, 70), cv::Scalar(40, 40, 160), cv::FILLED);
    m.update(frame);
    EXPECT_FALSE(m.any()) << "frame " << f;
  }
}

TEST(InPlaceMotion, AShakingCameraKeepsNothing)
{
  const cv::Mat bg = make_background(kSize);
  InPlaceMotion m(finder());
  for (int f = 0; f < 100; ++f) {
    cv::Mat frame;
    const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, (f % 2) * 3.0, 0, 1, (f % 3) * 2.0);
    cv::warpAffine(bg, frame, shift, kSize, cv::INTER_LINEAR, cv::BORDER_REFLECT);
    m.update(frame);
    EXPECT_FALSE(m.any()) << "frame " << f;
  }
}

TEST(InPlaceMotion, OffByDefaultAndRefusesBadSettings)
{
  const cv::Mat bg = make_background(kSize);
  InPlaceMotion off;
  EXPECT_EQ(off.params().min_frames, 0);
  for (int f = 0; f < 100; ++f)
    off.update(runner_frame(bg, f));
  EXPECT_FALSE(off.any());

  InPlaceParams p = finder();
  p.min_frames = -1;
  EXPECT_THROW(InPlaceMotion{p}, std::invalid_argument);
  p = finder();
  p.min_activity = 0;
  EXPECT_THROW(InPlaceMotion{p}, std::invalid_argument);
  p = finder();
  p.lag_frames = 0;
  EXPECT_THROW(InPlaceMotion{p}, std::invalid_argument);
  p = finder();
  p.time_constant_frames = NAN;
  EXPECT_THROW(InPlaceMotion{p}, std::invalid_argument);
  InPlaceMotion m(finder());
  EXPECT_THROW(m.update(cv::Mat()), std::invalid_argument);
  EXPECT_THROW(m.update(cv::Mat(10, 10, CV_32F, cv::Scalar(0))), std::invalid_argument);
}

// The subtractor learns the runner into its background (they were there from the first frame):
// without the finder the body is not foreground after a few seconds; with it, it is.
TEST(InPlaceMotion, TheSubtractorKeepsARunnerItWouldLearn)
{
  const cv::Mat bg = make_background(kSize);
  BackgroundParams without;
  BackgroundParams with;
  with.in_place = finder();
  BackgroundSubtractor a(without), b(with);
  cv::Mat mask_a, mask_b;
  std::vector<Blob> blobs_a, blobs_b;
  for (int f = 0; f < 125; ++f) {
    const cv::Mat frame = runner_frame(bg, f);
    a.apply(frame, mask_a, blobs_a);
    b.apply(frame, mask_b, blobs_b);
  }
  const cv::Rect body(74, 24, 12, 32); // covered at every bob and sway
  EXPECT_LT(cv::countNonZero(mask_a(body)), body.area() / 10) << "learned into the background";
  EXPECT_GE(cv::countNonZero(mask_b(body)), body.area() * 8 / 10) << "kept by the finder";
  EXPECT_GE(cv::countNonZero(mask_b(cv::Rect(66, 80, 28, 1))), 24) << "and the legs' sweep";
  EXPECT_FALSE(blobs_b.empty());
}
