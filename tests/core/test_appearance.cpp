// SPDX-License-Identifier: LGPL-2.1-or-later
// Colour appearances of people: histograms of their foreground, compared by Bhattacharyya
// distance, and their use by the tracker.
#include "locomotion/appearance.hpp"
#include "locomotion/tracker.hpp"

#include "tracker_scene.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <stdexcept>

using namespace locomotion;

namespace
{

// A 160 x 120 BGR frame of grey ground with a person-sized box of `cloth` at `box`, and its mask
// (255 inside the box).
struct Picture {
  cv::Mat frame{120, 160, CV_8UC3, cv::Scalar(128, 128, 128)};
  cv::Mat mask{120, 160, CV_8UC1, cv::Scalar(0)};
  void person(const cv::Rect &box, const cv::Scalar &cloth)
  {
    frame(box).setTo(cloth);
    mask(box).setTo(255);
  }
};

} // namespace

TEST(Appearance, SameClothesAreCloseOtherClothesFar)
{
  Picture pic;
  const cv::Rect left(20, 20, 16, 48), right(90, 20, 16, 48);
  pic.person(left, cv::Scalar(30, 30, 200));  // red (BGR)
  pic.person(right, cv::Scalar(200, 60, 30)); // blue
  AppearanceMeter meter;
  const Appearance red = meter.measure(pic.frame, pic.mask, 1.0, left);
  const Appearance blue = meter.measure(pic.frame, pic.mask, 1.0, right);
  ASSERT_FALSE(red.empty());
  ASSERT_FALSE(blue.empty());
  EXPECT_NEAR(red.distance(red), 0.0, 1e-6);
  EXPECT_GT(red.distance(blue), 0.99);
  // Only the foreground counts: the same box grown over grey ground (mask 0) reads the same.
  const Appearance grown = meter.measure(pic.frame, pic.mask, 1.0, {14, 14, 28, 60});
  EXPECT_LT(red.distance(grown), 0.05);
  // A mask at half resolution samples the same pixels' colours.
  cv::Mat coarse;
  cv::resize(pic.mask, coarse, {80, 60}, 0, 0, cv::INTER_NEAREST);
  EXPECT_LT(red.distance(meter.measure(pic.frame, coarse, 2.0, left)), 0.05);
  // A BGRx frame reads as its BGR.
  cv::Mat bgrx;
  cv::cvtColor(pic.frame, bgrx, cv::COLOR_BGR2BGRA);
  EXPECT_LT(red.distance(meter.measure(bgrx, pic.mask, 1.0, left)), 1e-6);
}

TEST(Appearance, WhereTheColoursAreCounts)
{
  // A red top over blue trousers, and a blue top over red trousers: the same colours in all,
  // told apart by the upper body's and the legs' own histograms.
  Picture pic;
  const cv::Rect a(20, 16, 16, 64), b(90, 16, 16, 64);
  const cv::Scalar red(30, 30, 200), blue(200, 60, 30);
  pic.person(a, red);
  pic.person({a.x, a.y + 32, a.width, 32}, blue);
  pic.person(b, blue);
  pic.person({b.x, b.y + 32, b.width, 32}, red);
  AppearanceMeter meter;
  const Appearance first = meter.measure(pic.frame, pic.mask, 1.0, a);
  const Appearance second = meter.measure(pic.frame, pic.mask, 1.0, b);
  EXPECT_GT(first.distance(second), 0.99);
  EXPECT_EQ(first.part_pixels[0], first.part_pixels[1]);
  EXPECT_EQ(first.pixels, first.part_pixels[0] + first.part_pixels[1]);
  // Legs hidden (mask only on the upper body): the upper body alone decides.
  Picture top;
  top.person({a.x, a.y, a.width, 32}, red);
  const Appearance upper = meter.measure(top.frame, top.mask, 1.0, a);
  EXPECT_EQ(upper.part_pixels[1], 0);
  EXPECT_LT(upper.distance(first), 1e-6);
  EXPECT_GT(upper.distance(second), 0.99);
  // Blending a part the track lacks takes it as it is.
  Appearance track = upper;
  track.blend(first, 0.1);
  EXPECT_LT(track.distance(first), 1e-6);
  EXPECT_EQ(track.part_pixels[1], first.part_pixels[1]);
}

TEST(Appearance, HeadAndFeetAreLeftOut)
{
  Picture pic;
  const cv::Rect box(40, 16, 16, 64);
  pic.person(box, cv::Scalar(30, 160, 30));               // green clothes
  pic.person({40, 16, 16, 6}, cv::Scalar(20, 20, 20));    // dark hair
  pic.person({40, 74, 16, 6}, cv::Scalar(240, 240, 240)); // white shoes
  AppearanceMeter meter;
  Picture plain;
  plain.person(box, cv::Scalar(30, 160, 30));
  EXPECT_LT(meter.measure(pic.frame, pic.mask, 1.0, box)
                .distance(meter.measure(plain.frame, plain.mask, 1.0, box)),
            1e-6);
}

TEST(Appearance, BlendFollowsTheNewerAndEmptyTellsNothing)
{
  Picture pic;
  const cv::Rect a(20, 20, 16, 48), b(90, 20, 16, 48);
  pic.person(a, cv::Scalar(30, 30, 200));
  pic.person(b, cv::Scalar(200, 60, 30));
  AppearanceMeter meter;
  const Appearance red = meter.measure(pic.frame, pic.mask, 1.0, a);
  const Appearance blue = meter.measure(pic.frame, pic.mask, 1.0, b);
  Appearance track;
  track.blend(red, 0.1); // an empty appearance takes the first one as it is
  EXPECT_NEAR(track.distance(red), 0.0, 1e-6);
  for (int i = 0; i < 60; ++i)
    track.blend(blue, 0.1);
  EXPECT_LT(track.distance(blue), 0.05);
  EXPECT_EQ(Appearance{}.distance(red), 0.0);
  EXPECT_TRUE(meter.measure(pic.frame, pic.mask, 1.0, {200, 200, 10, 10}).empty());
  EXPECT_THROW(meter.measure(cv::Mat(10, 10, CV_8UC1), pic.mask, 1.0, a), std::invalid_argument);
  EXPECT_THROW(meter.measure(pic.frame, pic.mask, 0.0, a), std::invalid_argument);
}

// With the frame the tracker keeps each track's colours; without it, none; bad settings throw.
TEST(Appearance, TrackerKeepsTheColoursOfItsTracks)
{
  const Camera cam = tracker_scene::test_camera();
  tracker_scene::Scene scene(cam, 1);
  scene.person(0.0, 8.0, 1.75);
  cv::Mat frame(scene.mask.size(), CV_8UC3, cv::Scalar(128, 128, 128));
  frame.setTo(cv::Scalar(30, 30, 200), scene.mask);
  PersonTracker with(cam), without(cam);
  for (int f = 0; f < 3; ++f) {
    with.update(scene.mask, 1.0, scene.blobs(), f / 25.0, frame);
    without.update(scene.mask, 1.0, scene.blobs(), f / 25.0);
  }
  ASSERT_EQ(with.tracks().size(), 1u);
  ASSERT_EQ(without.tracks().size(), 1u);
  EXPECT_FALSE(with.tracks()[0].appearance.empty());
  EXPECT_TRUE(without.tracks()[0].appearance.empty());
  TrackerParams bad;
  bad.appearance_cost = -1;
  EXPECT_THROW(PersonTracker(cam, bad), std::invalid_argument);
  bad = TrackerParams{};
  bad.appearance_rate = 0;
  EXPECT_THROW(PersonTracker(cam, bad), std::invalid_argument);
}
