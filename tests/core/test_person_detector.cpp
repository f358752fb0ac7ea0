// SPDX-License-Identifier: LGPL-2.1-or-later
// Person hypotheses from synthetic masks of people and other objects seen by a known camera.
#include "locomotion/person_detector.hpp"

#include "tracker_scene.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

using namespace locomotion;
using tracker_scene::Scene;

namespace
{

std::vector<PersonHypothesis> detect(Scene &scene, const DetectionParams &p = {})
{
  PersonDetector detector(p);
  std::vector<PersonHypothesis> people;
  detector.detect(scene.mask, scene.scale, scene.blobs(), scene.camera, people);
  return people;
}

} // namespace

class DetectorAtScale : public ::testing::TestWithParam<double>
{
};

TEST_P(DetectorAtScale, OnePersonHasTheTrueHeightAndPlace)
{
  const Camera cam = tracker_scene::test_camera();
  for (const Eigen::Vector2d &truth : {Eigen::Vector2d(0, 8), Eigen::Vector2d(-2.5, 6),
                                       Eigen::Vector2d(3, 11), Eigen::Vector2d(1, 5)}) {
    Scene scene(cam, GetParam());
    scene.person(truth.x(), truth.y(), 1.75);
    const auto people = detect(scene);
    ASSERT_EQ(people.size(), 1u) << "person at " << truth.transpose();
    EXPECT_NEAR(people[0].height_m, 1.75, 0.05) << "person at " << truth.transpose();
    EXPECT_LT((people[0].ground - truth).norm(), 0.1) << "person at " << truth.transpose();
    EXPECT_NEAR(people[0].width_m, 0.45, 0.1);
  }
}

TEST_P(DetectorAtScale, TwoPeopleSideBySideInOneBlobAreSplit)
{
  const Camera cam = tracker_scene::test_camera();
  Scene scene(cam, GetParam());
  // 0.42 m apart, centre to centre: their 0.45 m wide bodies touch and make one blob.
  scene.person(0.0, 8, 1.70);
  scene.person(0.42, 8, 1.82);
  ASSERT_EQ(scene.blobs().size(), 1u);
  auto people = detect(scene);
  ASSERT_EQ(people.size(), 2u);
  std::sort(people.begin(), people.end(),
            [](const auto &a, const auto &b) { return a.ground.x() < b.ground.x(); });
  EXPECT_NEAR(people[0].height_m, 1.70, 0.05);
  EXPECT_NEAR(people[1].height_m, 1.82, 0.05);
  EXPECT_NEAR(people[0].ground.x(), 0.0, 0.1);
  EXPECT_NEAR(people[1].ground.x(), 0.42, 0.1);
  EXPECT_NEAR(people[0].ground.y(), 8.0, 0.1);
  EXPECT_NEAR(people[1].ground.y(), 8.0, 0.1);
}

TEST_P(DetectorAtScale, ThreePeopleInARowAreSplit)
{
  const Camera cam = tracker_scene::test_camera();
  Scene scene(cam, GetParam());
  for (double x : {-0.5, -0.05, 0.4})
    scene.person(x, 7, 1.75);
  ASSERT_EQ(scene.blobs().size(), 1u);
  EXPECT_EQ(detect(scene).size(), 3u);
}

TEST_P(DetectorAtScale, AFragmentedPersonIsOne)
{
  const Camera cam = tracker_scene::test_camera();
  Scene scene(cam, GetParam());
  scene.person(1.0, 9, 1.75, /*gap_z=*/0.9); // legs cut from the torso
  ASSERT_EQ(scene.blobs().size(), 2u);
  const auto people = detect(scene);
  ASSERT_EQ(people.size(), 1u);
  EXPECT_NEAR(people[0].height_m, 1.75, 0.05);
  EXPECT_LT((people[0].ground - Eigen::Vector2d(1.0, 9)).norm(), 0.1);
}

INSTANTIATE_TEST_SUITE_P(MaskScales, DetectorAtScale, ::testing::Values(1.0, 2.0));

TEST(PersonDetector, ObjectsOfImpossibleSizeAreNotPeople)
{
  const Camera cam = tracker_scene::test_camera();
  struct Case {
    const char *what;
    double x0, x1, y, z0, z1;
  };
  for (const Case &c : {Case{"car", -2, 2.2, 8, 0, 1.5}, Case{"dog", 0, 0.7, 7, 0, 0.6},
                        Case{"bird", 0, 0.25, 8, 2.5, 2.7}, Case{"lorry", -1, 1.5, 10, 0, 3.2},
                        Case{"pole", 1, 1.2, 9, 0, 3.0}}) {
    Scene scene(cam, 1);
    scene.quad(c.x0, c.x1, c.y, c.z0, c.z1);
    ASSERT_EQ(scene.blobs().size(), 1u) << c.what;
    EXPECT_TRUE(detect(scene).empty()) << c.what;
  }
  // A car next to a person: the person is still found, the car is not.
  Scene scene(cam, 1);
  scene.quad(-3, 0.4, 8, 0, 1.45);
  scene.person(0.55, 8);
  ASSERT_EQ(scene.blobs().size(), 1u);
  const auto people = detect(scene);
  ASSERT_EQ(people.size(), 1u) << "person beside a car";
  EXPECT_NEAR(people[0].height_m, 1.75, 0.05);
}

TEST(PersonDetector, HeightGateFollowsTheParameters)
{
  const Camera cam = tracker_scene::test_camera();
  Scene scene(cam, 1);
  scene.person(0, 8, 1.2); // a child
  EXPECT_TRUE(detect(scene).empty());
  DetectionParams p;
  p.min_height_m = 1.0;
  EXPECT_EQ(detect(scene, p).size(), 1u);
}

TEST(PersonDetector, RejectsBadInput)
{
  const Camera cam = tracker_scene::test_camera();
  PersonDetector d;
  std::vector<PersonHypothesis> out;
  EXPECT_THROW(d.detect(cv::Mat(), 1, {}, cam, out), std::invalid_argument);
  EXPECT_THROW(d.detect(cv::Mat::zeros(480, 640, CV_8UC3), 1, {}, cam, out), std::invalid_argument);
  // A half-size mask given as full size.
  EXPECT_THROW(d.detect(cv::Mat::zeros(240, 320, CV_8U), 1, {}, cam, out), std::invalid_argument);
  EXPECT_NO_THROW(d.detect(cv::Mat::zeros(240, 320, CV_8U), 2, {}, cam, out));
  EXPECT_THROW(d.detect(cv::Mat::zeros(480, 640, CV_8U), 0, {}, cam, out), std::invalid_argument);
  DetectionParams p;
  p.min_height_m = 2.1;
  EXPECT_THROW(PersonDetector{p}, std::invalid_argument);
  p = {};
  p.min_fill = 1.5;
  EXPECT_THROW(PersonDetector{p}, std::invalid_argument);
  p = {};
  p.trim_column_fill = 0.3; // above the cut fill
  EXPECT_THROW(PersonDetector{p}, std::invalid_argument);
  p = {};
  p.min_part_width_m = -0.1;
  EXPECT_THROW(PersonDetector{p}, std::invalid_argument);
  p = {};
  p.expected_depth_band = -1;
  EXPECT_THROW(PersonDetector{p}, std::invalid_argument);
}

namespace
{

// Frame-pixel box where an upright person of height h, 0.45 m wide, stands at (x, y).
cv::Rect upright(const Camera &cam, double x, double y, double h = 1.75)
{
  const cv::Point2d foot = cam.project(Eigen::Vector3d(x, y, 0));
  const cv::Point2d head = cam.project(Eigen::Vector3d(x, y, h));
  const double half_w = 0.225 * across_px_per_m(cam, Eigen::Vector3d(x, y, 0));
  return cv::Rect(cv::Point(int(std::lround(foot.x - half_w)), int(std::lround(head.y))),
                  cv::Point(int(std::lround(foot.x + half_w)), int(std::lround(foot.y))));
}

std::vector<PersonHypothesis> by_x(std::vector<PersonHypothesis> people)
{
  std::sort(people.begin(), people.end(),
            [](const auto &a, const auto &b) { return a.ground.x() < b.ground.x(); });
  return people;
}

} // namespace

TEST_P(DetectorAtScale, ATapeJoiningTwoPeopleIsCutAndTrimmedOff)
{
  // A 3 cm band at chest height (a flapping tape) joins two people 1 m apart into one blob: each
  // is found with their own body's width, none of the tape.
  const Camera cam = tracker_scene::test_camera();
  Scene scene(cam, GetParam());
  scene.person(0.0, 8, 1.72);
  scene.person(1.0, 8, 1.78);
  scene.quad(0.2, 0.8, 8, 1.2, 1.23);
  ASSERT_EQ(scene.blobs().size(), 1u);
  const auto people = by_x(detect(scene));
  ASSERT_EQ(people.size(), 2u);
  const double truth_x[] = {0.0, 1.0}, truth_h[] = {1.72, 1.78};
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(people[i].ground.x(), truth_x[i], 0.1);
    EXPECT_NEAR(people[i].ground.y(), 8, 0.1);
    EXPECT_NEAR(people[i].height_m, truth_h[i], 0.05);
    EXPECT_NEAR(people[i].width_m, 0.45, 0.1) << "person " << i << " box " << people[i].box;
  }
}

TEST_P(DetectorAtScale, WhatAPersonHoldsOutIsNotTheirWidth)
{
  // A 3 cm pole held out 0.5 m to the side at hip height.
  const Camera cam = tracker_scene::test_camera();
  Scene scene(cam, GetParam());
  scene.person(0.5, 9, 1.75);
  scene.quad(0.725, 1.225, 9, 0.97, 1.0);
  const auto people = detect(scene);
  ASSERT_EQ(people.size(), 1u);
  EXPECT_NEAR(people[0].width_m, 0.45, 0.08);
  EXPECT_NEAR(people[0].ground.x(), 0.5, 0.1);
  EXPECT_NEAR(people[0].height_m, 1.75, 0.05);
}

TEST_P(DetectorAtScale, APersonBehindAPoleIsOne)
{
  // A 6 cm pole hides a band down the middle of the body but for the feet: the halves are too
  // narrow to be people and stay one.
  const Camera cam = tracker_scene::test_camera();
  Scene scene(cam, GetParam());
  const double x = -0.5, y = 8, shoulders = 0.82 * 1.75;
  scene.quad(x - 0.225, x - 0.03, y, 0, shoulders);
  scene.quad(x + 0.03, x + 0.225, y, 0, shoulders);
  scene.quad(x - 0.1, x - 0.03, y, shoulders, 1.75);
  scene.quad(x + 0.03, x + 0.1, y, shoulders, 1.75);
  scene.quad(x - 0.225, x + 0.225, y, 0, 0.1);
  ASSERT_EQ(scene.blobs().size(), 1u);
  const auto people = detect(scene);
  ASSERT_EQ(people.size(), 1u);
  EXPECT_NEAR(people[0].ground.x(), x, 0.1);
  EXPECT_NEAR(people[0].height_m, 1.75, 0.05);
}

TEST(PersonDetector, ABlobOfTwoExpectedPeopleSideBySideIsSplitBetweenThem)
{
  // Two people shoulder to shoulder without a head to tell them apart (one flat block 0.9 m
  // wide): one person by itself, two where two tracks expect them side by side.
  const Camera cam = tracker_scene::test_camera();
  Scene scene(cam, 1);
  const double y = 8;
  scene.quad(-0.45, 0.45, y, 0, 1.75);
  PersonDetector detector;
  std::vector<PersonHypothesis> people;
  detector.detect(scene.mask, scene.scale, scene.blobs(), cam, people);
  ASSERT_EQ(people.size(), 1u);

  detector.detect(scene.mask, scene.scale, scene.blobs(), cam,
                  {upright(cam, -0.225, y), upright(cam, 0.225, y)}, people);
  people = by_x(people);
  ASSERT_EQ(people.size(), 2u);
  EXPECT_NEAR(people[0].ground.x(), -0.225, 0.1);
  EXPECT_NEAR(people[1].ground.x(), 0.225, 0.1);
  for (const auto &h : people) {
    EXPECT_NEAR(h.ground.y(), y, 0.1);
    EXPECT_NEAR(h.height_m, 1.75, 0.05);
    EXPECT_NEAR(h.width_m, 0.45, 0.08);
  }

  // Two expected boxes almost on one another (one person tracked twice), or one person expected
  // 2 m behind the other (crossing in depth): nothing to split.
  detector.detect(scene.mask, scene.scale, scene.blobs(), cam,
                  {upright(cam, -0.05, y), upright(cam, 0.05, y)}, people);
  EXPECT_EQ(people.size(), 1u);
  detector.detect(scene.mask, scene.scale, scene.blobs(), cam,
                  {upright(cam, -0.225, y), upright(cam, 0.3, y + 2)}, people);
  EXPECT_EQ(people.size(), 1u);
}

// The height gate's tolerance is the larger of 0.1 m and 3 frame pixels at the person: a mask
// 20 px tall that lost a pixel or two at the head and feet (measured 1.36 m) is a person 40 m
// away, while the same 1.36 m at 8 m (about 90 px tall) is too short.
TEST(PersonDetector, HeightToleranceHoldsAFewPixelsOfASmallPerson)
{
  const Camera cam = tracker_scene::test_camera();
  for (const double y : {40.0, 8.0}) {
    Scene scene(cam, 1);
    scene.person(0.0, y, 1.36);
    const auto people = detect(scene);
    const bool far = y > 20;
    ASSERT_EQ(people.size(), far ? 1u : 0u) << "1.36 m at " << y << " m";
    if (far) {
      EXPECT_NEAR(people[0].height_m, 1.36, 0.08);
    }
  }
  // A mask at half resolution measures the same far person the same way.
  Scene coarse(cam, 2);
  coarse.person(0.0, 40.0, 1.36);
  EXPECT_EQ(detect(coarse).size(), 1u);
  DetectionParams strict;
  strict.height_tolerance_px = 0;
  Scene far(cam, 1);
  far.person(0.0, 40.0, 1.36);
  EXPECT_TRUE(detect(far, strict).empty()) << "0.1 m alone keeps the gate at 1.4 m";
}

TEST(PersonDetector, PiecesInsideAnExpectedBoxMakeOnePerson)
{
  // Head, chest and two shins, apart in the mask (clothes of the ground's colour between them):
  // no pair of them is a person, all four together are, where a track expects one.
  const Camera cam = tracker_scene::test_camera();
  Scene scene(cam, 1);
  const double x = 0.5, y = 8;
  scene.quad(x - 0.1, x + 0.1, y, 1.5, 1.75);      // head
  scene.quad(x - 0.225, x + 0.225, y, 0.95, 1.35); // chest
  scene.quad(x - 0.23, x - 0.13, y, 0.0, 0.45);    // shins
  scene.quad(x + 0.13, x + 0.23, y, 0.0, 0.45);
  ASSERT_EQ(scene.blobs().size(), 4u);
  for (const auto &h : detect(scene))
    ADD_FAILURE() << "without the track: " << h.box << " h " << h.height_m << " w " << h.width_m
                  << " at " << h.ground.transpose();

  const cv::Point2d foot = cam.project(Eigen::Vector3d(x, y, 0));
  const cv::Point2d head = cam.project(Eigen::Vector3d(x, y, 1.75));
  const double half_w = 0.25 * across_px_per_m(cam, Eigen::Vector3d(x, y, 0));
  const cv::Rect expected(cv::Point(int(foot.x - half_w), int(head.y)),
                          cv::Point(int(foot.x + half_w), int(foot.y)));
  PersonDetector detector;
  std::vector<PersonHypothesis> people;
  detector.detect(scene.mask, scene.scale, scene.blobs(), cam, {expected}, people);
  ASSERT_EQ(people.size(), 1u);
  EXPECT_NEAR(people[0].height_m, 1.75, 0.05);
  EXPECT_LT((people[0].ground - Eigen::Vector2d(x, y)).norm(), 0.1);

  // Pieces that two expected boxes share (two tracked people crossing) are nobody's.
  const cv::Rect beside = expected + cv::Point(expected.width / 3, 0);
  detector.detect(scene.mask, scene.scale, scene.blobs(), cam, {expected, beside}, people);
  EXPECT_TRUE(people.empty());
}

TEST(PersonDetector, PersonImageHeightsPerRow)
{
  // The small_far camera: the horizon at row 239.5 - 540 tan 10° ≈ 144.3.
  const Camera cam = Camera::from_simple({640, 480, 540, 6.5, 10});
  std::vector<double> rows;
  person_image_heights(cam, 1.5, rows);
  ASSERT_EQ(rows.size(), 480u);
  for (int y = 0; y <= 144; ++y)
    EXPECT_EQ(rows[size_t(y)], 0.0) << "row " << y << " is above the horizon";
  for (int y = 146; y < 480; ++y) {
    const auto foot = cam.ground_point({319.5, double(y)});
    ASSERT_TRUE(foot);
    EXPECT_NEAR(rows[size_t(y)], cam.pixel_height(*foot, 1.5), 1e-9);
    EXPECT_GT(rows[size_t(y)], rows[size_t(y - 1)]); // nearer rows, taller people
  }
  // A person 1.5 m tall 33 m away is about 24 px tall.
  const cv::Point2d foot = cam.project({0, 33, 0});
  EXPECT_NEAR(rows[size_t(std::lround(foot.y))], 24.0, 1.0);
}
