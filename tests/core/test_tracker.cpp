// SPDX-License-Identifier: LGPL-2.1-or-later
// The tracker on synthetic scenes of people moving on the ground with known paths.
#include "locomotion/tracker.hpp"

#include "tracker_scene.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <functional>

using namespace locomotion;
using tracker_scene::Scene;

namespace
{

constexpr double kFps = 30;
constexpr double kPi = 3.14159265358979323846;

// Angle difference wrapped to (-π, π].
double angle_diff(double a, double b)
{
  return std::remainder(a - b, 2 * kPi);
}

// Runs frames 0..n-1, drawing each with draw(scene, t) and feeding the tracker; after each frame
// calls check(frame, t) if given.
void run(PersonTracker &tracker, Scene &scene, int n,
         const std::function<void(Scene &, double)> &draw,
         const std::function<void(int, double)> &check = {}, int first_frame = 0)
{
  for (int i = first_frame; i < first_frame + n; ++i) {
    const double t = i / kFps;
    scene.clear();
    draw(scene, t);
    tracker.update(scene.mask, scene.scale, scene.blobs(), t);
    if (check)
      check(i, t);
  }
}

const Track *nearest(const PersonTracker &tracker, const Eigen::Vector2d &p)
{
  const Track *best = nullptr;
  for (const Track &k : tracker.tracks())
    if (!best || (k.ground - p).norm() < (best->ground - p).norm())
      best = &k;
  return best;
}

int confirmed_count(const PersonTracker &tracker)
{
  int n = 0;
  for (const Track &k : tracker.tracks())
    n += k.status == TrackStatus::Confirmed;
  return n;
}

} // namespace

class WalkerAtScale : public ::testing::TestWithParam<double>
{
};

TEST_P(WalkerAtScale, OneWalkerOneTrackWithTrueMotion)
{
  const Camera cam = tracker_scene::test_camera();
  Scene scene(cam, GetParam());
  PersonTracker tracker(cam);
  const double speed = 1.3;
  auto at = [&](double t) { return Eigen::Vector2d(-3 + speed * t, 8); };
  double worst_speed = 0, worst_heading = 0;
  run(
      tracker, scene, 140, [&](Scene &s, double t) { s.person(at(t).x(), at(t).y(), 1.75); },
      [&](int i, double) {
        if (i < 60)
          return;
        ASSERT_EQ(tracker.tracks().size(), 1u) << "frame " << i;
        const Track &k = tracker.tracks()[0];
        worst_speed = std::max(worst_speed, std::abs(k.speed_mps - speed));
        worst_heading = std::max(worst_heading, std::abs(angle_diff(k.heading, 0.0)));
      });
  ASSERT_EQ(tracker.tracks().size(), 1u);
  const Track &k = tracker.tracks()[0];
  EXPECT_EQ(k.status, TrackStatus::Confirmed);
  EXPECT_EQ(k.hits, 140);
  EXPECT_LT(worst_speed, 0.1) << "speed error over frames 60-139";
  EXPECT_LT(worst_heading, 0.1) << "heading error (rad) over frames 60-139";
  EXPECT_TRUE(k.heading_known);
  EXPECT_NEAR(k.height_m, 1.75, 0.05);
  EXPECT_LT((k.ground - at(139 / kFps)).norm(), 0.1);
  // Image points are the projections of the track.
  EXPECT_LT(cv::norm(k.foot_px - cam.project(Eigen::Vector3d(k.ground.x(), k.ground.y(), 0))),
            1e-6);
  EXPECT_NEAR(k.box.y + k.box.height, cam.project(Eigen::Vector3d(at(139 / kFps).x(), 8, 0)).y,
              1 + GetParam());
  EXPECT_DOUBLE_EQ(k.first_seen, 0.0);
  EXPECT_DOUBLE_EQ(k.last_seen, 139 / kFps);
  EXPECT_GT(k.confidence, 0.99);
  std::printf("walker (mask scale %.0f): worst speed error %.3f m/s, worst heading error %.3f "
              "rad, height %.3f m, ground error %.3f m\n",
              GetParam(), worst_speed, worst_heading, k.height_m,
              (k.ground - at(139 / kFps)).norm());
}

INSTANTIATE_TEST_SUITE_P(MaskScales, WalkerAtScale, ::testing::Values(1.0, 2.0));

TEST(PersonTracker, WalkerTowardsTheCameraHeadsDown)
{
  const Camera cam = tracker_scene::test_camera();
  Scene scene(cam, 1);
  PersonTracker tracker(cam);
  // Walking along -Y (towards the camera) at 1.3 m/s from 11 m to 6.5 m.
  auto at = [](double t) { return Eigen::Vector2d(1.0, 11 - 1.3 * t); };
  run(tracker, scene, 100, [&](Scene &s, double t) { s.person(at(t).x(), at(t).y()); });
  ASSERT_EQ(tracker.tracks().size(), 1u);
  const Track &k = tracker.tracks()[0];
  EXPECT_NEAR(k.speed_mps, 1.3, 0.1);
  EXPECT_NEAR(angle_diff(k.heading, -kPi / 2), 0.0, 0.1);
  EXPECT_NEAR(k.height_m, 1.75, 0.05);
  EXPECT_LT((k.ground - at(99 / kFps)).norm(), 0.1);
}

TEST(PersonTracker, ConfirmsAfterConfirmFrames)
{
  const Camera cam = tracker_scene::test_camera();
  Scene scene(cam, 1);
  TrackerParams p;
  p.confirm_frames = 4;
  PersonTracker tracker(cam, p);
  run(
      tracker, scene, 6, [](Scene &s, double t) { s.person(0.5 * t, 8); },
      [&](int i, double) {
        ASSERT_EQ(tracker.tracks().size(), 1u);
        EXPECT_EQ(tracker.tracks()[0].status,
                  i + 1 >= 4 ? TrackStatus::Confirmed : TrackStatus::Tentative)
            << "frame " << i;
        // Only confirmed tracks are held from the background model.
        EXPECT_EQ(tracker.hold_regions().size(), i + 1 >= 4 ? 1u : 0u);
      });
}

TEST(PersonTracker, TwoPeopleCrossingKeepTheirIds)
{
  const Camera cam = tracker_scene::test_camera();
  Scene scene(cam, 1);
  PersonTracker tracker(cam);
  // A walks right at 7 m, B walks left at 9 m; in the image A passes in front of B at t ≈ 2.3 s.
  auto a = [](double t) { return Eigen::Vector2d(-3 + 1.3 * t, 7); };
  auto b = [](double t) { return Eigen::Vector2d(3 - 1.3 * t, 9); };
  auto draw = [&](Scene &s, double t) {
    s.person(a(t).x(), a(t).y(), 1.70);
    s.person(b(t).x(), b(t).y(), 1.85);
  };
  int id_a = 0, id_b = 0, frames_merged = 0;
  run(tracker, scene, 140, draw, [&](int i, double t) {
    if (scene.blobs().size() == 1)
      ++frames_merged;
    if (i == 40) {
      ASSERT_EQ(confirmed_count(tracker), 2);
      id_a = nearest(tracker, a(t))->id;
      id_b = nearest(tracker, b(t))->id;
      ASSERT_NE(id_a, id_b);
    }
  });
  EXPECT_GT(frames_merged, 5) << "the scene must make the two people one blob for a while";
  const double t = 139 / kFps;
  EXPECT_EQ(confirmed_count(tracker), 2);
  EXPECT_EQ(tracker.tracks().size(), 2u);
  const Track *ka = nearest(tracker, a(t)), *kb = nearest(tracker, b(t));
  EXPECT_EQ(ka->id, id_a);
  EXPECT_EQ(kb->id, id_b);
  EXPECT_LT((ka->ground - a(t)).norm(), 0.1);
  EXPECT_LT((kb->ground - b(t)).norm(), 0.1);
  EXPECT_NEAR(angle_diff(ka->heading, 0), 0, 0.1);
  EXPECT_NEAR(angle_diff(kb->heading, kPi), 0, 0.1);
  EXPECT_NEAR(ka->height_m, 1.70, 0.05);
  EXPECT_NEAR(kb->height_m, 1.85, 0.05);
  std::printf("crossing: %d frames with one blob, ids kept\n", frames_merged);
}

TEST(PersonTracker, TwoPeopleSideBySideInOneBlobGiveTwoTracks)
{
  const Camera cam = tracker_scene::test_camera();
  Scene scene(cam, 1);
  PersonTracker tracker(cam);
  auto draw = [](Scene &s, double t) {
    s.person(-2 + 1.2 * t, 8, 1.72);
    s.person(-1.58 + 1.2 * t, 8, 1.80);
  };
  run(tracker, scene, 60, draw, [&](int, double) { ASSERT_EQ(scene.blobs().size(), 1u); });
  ASSERT_EQ(tracker.tracks().size(), 2u);
  EXPECT_EQ(confirmed_count(tracker), 2);
  for (const Track &k : tracker.tracks()) {
    EXPECT_NEAR(k.speed_mps, 1.2, 0.1);
    EXPECT_NEAR(k.ground.y(), 8, 0.1);
  }
}

TEST(PersonTracker, PeopleWhoWalkTogetherKeepTheirIdsWhereTheirBlobShowsNoHeads)
{
  // Two people walk away side by side, 0.45 m apart: for a second their blob is one flat block
  // with no heads to split at (as a mask often is at a distance); the tracks split it between
  // them, both stay detected, and each keeps its person.
  const Camera cam = tracker_scene::test_camera();
  Scene scene(cam, 1);
  PersonTracker tracker(cam);
  auto y_at = [](double t) { return 6 + 1.2 * t; };
  auto draw = [&](Scene &s, double t) {
    const bool merged = t >= 1.0 && t < 2.0;
    if (merged) {
      s.quad(-0.45, 0.45, y_at(t), 0, 1.75);
    } else {
      s.person(-0.225, y_at(t), 1.75);
      s.person(0.225, y_at(t), 1.75);
    }
  };
  run(tracker, scene, 30, draw);
  ASSERT_EQ(confirmed_count(tracker), 2);
  const int left = nearest(tracker, {-0.225, y_at(29 / kFps)})->id;
  const int right = nearest(tracker, {0.225, y_at(29 / kFps)})->id;
  ASSERT_NE(left, right);
  run(
      tracker, scene, 60, draw,
      [&](int i, double t) {
        ASSERT_EQ(tracker.tracks().size(), 2u) << "frame " << i;
        for (const Track &k : tracker.tracks()) {
          EXPECT_EQ(k.status, TrackStatus::Confirmed) << "frame " << i;
          EXPECT_EQ(k.misses, 0) << "frame " << i << " id " << k.id;
          const double x = k.id == left ? -0.225 : 0.225;
          EXPECT_LT((k.ground - Eigen::Vector2d(x, y_at(t))).norm(), 0.25)
              << "frame " << i << " id " << k.id << " at " << k.ground.transpose();
        }
      },
      30);
}

TEST(PersonTracker, AFragmentedPersonGivesOneTrack)
{
  const Camera cam = tracker_scene::test_camera();
  Scene scene(cam, 1);
  PersonTracker tracker(cam);
  run(
      tracker, scene, 60, [](Scene &s, double t) { s.person(-1 + 1.3 * t, 9, 1.75, 0.9); },
      [&](int, double) { ASSERT_EQ(scene.blobs().size(), 2u); });
  ASSERT_EQ(tracker.tracks().size(), 1u);
  EXPECT_NEAR(tracker.tracks()[0].height_m, 1.75, 0.05);
  EXPECT_NEAR(tracker.tracks()[0].speed_mps, 1.3, 0.1);
}

TEST(PersonTracker, AStandingPersonWhoBreaksIntoARunKeepsTheId)
{
  // Stands for 2 s, then runs at 3.5 m/s; the mask loses them for the first 6 frames of the run
  // (0.7 m: beyond the gate of a filter that has learned they stand still).
  const Camera cam = tracker_scene::test_camera();
  auto at = [](double t) {
    const double run_from = 60 / kFps;
    return Eigen::Vector2d(-1 + 3.5 * std::max(0.0, t - run_from), 8);
  };
  auto ids_after = [&](const TrackerParams &p) {
    Scene scene(cam, 1);
    PersonTracker tracker(cam, p);
    std::vector<int> ids;
    run(
        tracker, scene, 90,
        [&](Scene &s, double t) {
          if (t < 60 / kFps || t >= 66 / kFps)
            s.person(at(t).x(), at(t).y());
        },
        [&](int i, double) {
          if (i >= 66)
            for (const Track &k : tracker.tracks())
              if (k.status == TrackStatus::Confirmed &&
                  std::find(ids.begin(), ids.end(), k.id) == ids.end())
                ids.push_back(k.id);
        });
    return ids;
  };
  EXPECT_EQ(ids_after({}), std::vector<int>{1});
  // The second pass is what keeps the id: without it the runner is a new person.
  TrackerParams no_reacquire;
  no_reacquire.reacquire_speed_mps = 0;
  EXPECT_EQ(ids_after(no_reacquire), std::vector<int>{2});
}

TEST(PersonTracker, AReacquiredPersonMustBeOfTheirHeight)
{
  // Someone else, 0.3 m taller, appears where a lost person was: a new id.
  const Camera cam = tracker_scene::test_camera();
  Scene scene(cam, 1);
  PersonTracker tracker(cam);
  run(tracker, scene, 60, [&](Scene &s, double t) {
    if (t < 30 / kFps)
      s.person(0, 8, 1.6);
    else if (t >= 35 / kFps)
      s.person(0.5, 8, 1.9);
  });
  bool other = false;
  for (const Track &k : tracker.tracks())
    other = other || (k.id != 1 && k.status == TrackStatus::Confirmed);
  EXPECT_TRUE(other);
}

TEST(PersonTracker, APersonWhoStopsKeepsHeadingAndId)
{
  const Camera cam = tracker_scene::test_camera();
  Scene scene(cam, 1);
  PersonTracker tracker(cam);
  // Walks 3 s towards +X+Y at 45°, then stands for 60 s.
  const Eigen::Vector2d dir(std::sqrt(0.5), std::sqrt(0.5));
  auto at = [&](double t) -> Eigen::Vector2d {
    return Eigen::Vector2d(-2, 6) + dir * 1.3 * std::min(t, 3.0);
  };
  int id = 0;
  run(
      tracker, scene, 63 * 30, [&](Scene &s, double t) { s.person(at(t).x(), at(t).y()); },
      [&](int i, double) {
        ASSERT_EQ(tracker.tracks().size(), 1u) << "frame " << i;
        const Track &k = tracker.tracks()[0];
        if (i == 80)
          id = k.id;
        if (i > 80) {
          ASSERT_EQ(k.id, id);
          ASSERT_EQ(k.status, TrackStatus::Confirmed);
          ASSERT_NEAR(angle_diff(k.heading, kPi / 4), 0, 0.15) << "frame " << i;
        }
      });
  const Track &k = tracker.tracks()[0];
  EXPECT_LT(k.speed_mps, 0.05);
  EXPECT_LT((k.ground - at(100)).norm(), 0.1);
  EXPECT_NEAR(angle_diff(k.heading, kPi / 4), 0, 0.1);
}

TEST(PersonTracker, StandingPersonHiddenInABlobStaysWhileForegroundStays)
{
  const Camera cam = tracker_scene::test_camera();
  Scene scene(cam, 1);
  TrackerParams p;
  p.drop_frames = 10;
  PersonTracker tracker(cam, p);
  run(tracker, scene, 30, [](Scene &s, double) { s.person(0, 8); });
  ASSERT_EQ(confirmed_count(tracker), 1);
  const int id = tracker.tracks()[0].id;
  // A tall board is put up right behind the person: the blob is no person any more (too tall,
  // no head stands out), but the person's box is still foreground, so the track stays
  // confirmed and held far beyond drop-frames.
  auto with_board = [](Scene &s, double) {
    s.person(0, 8);
    s.quad(-1, 1, 8.3, 0, 2.6);
  };
  run(
      tracker, scene, 100, with_board,
      [&](int i, double) {
        ASSERT_TRUE(tracker.detections().empty()) << "frame " << i;
        ASSERT_EQ(tracker.tracks().size(), 1u) << "frame " << i;
        ASSERT_EQ(tracker.tracks()[0].status, TrackStatus::Confirmed) << "frame " << i;
        ASSERT_EQ(tracker.hold_regions().size(), 1u);
      },
      30);
  EXPECT_EQ(tracker.tracks()[0].id, id);
  EXPECT_LT((tracker.tracks()[0].ground - Eigen::Vector2d(0, 8)).norm(), 0.1);
  // The hold region covers the person's box with a margin.
  const cv::Rect hold = tracker.hold_regions()[0], box = tracker.tracks()[0].box;
  EXPECT_EQ(hold & box, box);
  EXPECT_GT(hold.area(), box.area());
  // Person and board go: the box is no longer foreground and the track is lost.
  run(
      tracker, scene, 10, [](Scene &, double) {}, {}, 130);
  EXPECT_TRUE(tracker.tracks().empty() || tracker.tracks()[0].status == TrackStatus::Lost);
}

TEST(PersonTracker, LostTracksArePredictedThenRemovedAfterDropFrames)
{
  const Camera cam = tracker_scene::test_camera();
  Scene scene(cam, 1);
  TrackerParams p;
  p.drop_frames = 20;
  PersonTracker tracker(cam, p);
  auto at = [](double t) { return Eigen::Vector2d(-2 + 1.3 * t, 8); };
  run(tracker, scene, 60, [&](Scene &s, double t) { s.person(at(t).x(), at(t).y()); });
  ASSERT_EQ(confirmed_count(tracker), 1);
  // The person vanishes (the mask is empty): lost for 19 frames, removed at the 20th, before
  // drop_seconds (2 s) has passed.
  run(
      tracker, scene, 20, [](Scene &, double) {},
      [&](int i, double t) {
        const int missing = i - 59;
        if (missing < 20) {
          ASSERT_EQ(tracker.tracks().size(), 1u) << missing << " frames missing";
          const Track &k = tracker.tracks()[0];
          EXPECT_EQ(k.status, TrackStatus::Lost);
          EXPECT_EQ(k.misses, missing);
          if (missing == 10) { // the position is predicted along the path
            EXPECT_LT((k.ground - at(t)).norm(), 0.15);
          }
          EXPECT_TRUE(tracker.hold_regions().empty());
        } else {
          EXPECT_TRUE(tracker.tracks().empty()) << missing << " frames missing";
        }
      },
      60);
}

TEST(PersonTracker, LostTracksAreRemovedAfterDropTimeAtAnyFrameRate)
{
  // The same person, vanishing after 3 s, at 7, 30 and 50 fps: the track is removed one second
  // of capture time after it was first missed (drop_seconds), however many frames that is.
  const Camera cam = tracker_scene::test_camera();
  for (const double fps : {7.0, 30.0, 50.0}) {
    SCOPED_TRACE(fps);
    Scene scene(cam, 1);
    TrackerParams p;
    p.drop_seconds = 1.0;
    p.confirm_frames = 3;
    PersonTracker tracker(cam, p);
    double first_missed = -1, removed = -1;
    for (int i = 0; removed < 0 && i < 10 * fps; ++i) {
      const double t = i / fps;
      scene.clear();
      if (t < 3.0)
        scene.person(-2 + 1.3 * t, 8);
      tracker.update(scene.mask, scene.scale, scene.blobs(), t);
      if (t < 3.0) {
        ASSERT_EQ(tracker.tracks().size(), 1u) << "t " << t;
        continue;
      }
      if (first_missed < 0)
        first_missed = t;
      if (tracker.tracks().empty())
        removed = t;
      else
        EXPECT_EQ(tracker.tracks()[0].status, TrackStatus::Lost) << "t " << t;
    }
    ASSERT_GE(removed, 0) << "never removed";
    EXPECT_GE(removed - first_missed, 1.0 - 1e-6);
    EXPECT_LT(removed - first_missed, 1.0 + 1.0 / fps - 1e-6);
  }
}

TEST(PersonTracker, ALostPersonWhoReappearsKeepsTheId)
{
  const Camera cam = tracker_scene::test_camera();
  Scene scene(cam, 1);
  PersonTracker tracker(cam);
  auto at = [](double t) { return Eigen::Vector2d(-2 + 1.3 * t, 8); };
  // Hidden for frames 40-54 (half a second behind a pillar, not in the mask).
  run(tracker, scene, 90, [&](Scene &s, double t) {
    if (t < 40 / kFps || t >= 55 / kFps)
      s.person(at(t).x(), at(t).y());
  });
  ASSERT_EQ(tracker.tracks().size(), 1u);
  EXPECT_EQ(tracker.tracks()[0].id, 1);
  EXPECT_EQ(tracker.tracks()[0].status, TrackStatus::Confirmed);
  EXPECT_LT((tracker.tracks()[0].ground - at(89 / kFps)).norm(), 0.1);
}

TEST(PersonTracker, ObjectsOfImpossibleHeightMakeNoTrack)
{
  const Camera cam = tracker_scene::test_camera();
  const std::pair<const char *, std::function<void(Scene &, double)>> objects[] = {
      {"car at 5 m/s", [](Scene &s, double t) { s.quad(-4 + 5 * t, -0.2 + 5 * t, 10, 0, 1.5); }},
      {"bird", [](Scene &s, double t) { s.quad(1 - 2 * t, 1.25 - 2 * t, 7, 2.5, 2.7); }},
      {"dog", [](Scene &s, double t) { s.quad(-1 + 0.5 * t, -0.4 + 0.5 * t, 6.5, 0, 0.55); }},
      {"lorry", [](Scene &s, double t) { s.quad(-3 + 3 * t, 0 + 3 * t, 12, 0, 3.2); }}};
  for (const auto &[what, draw] : objects) {
    Scene scene(cam, 1);
    PersonTracker tracker(cam);
    run(tracker, scene, 60, draw,
        [&](int i, double) { ASSERT_TRUE(tracker.tracks().empty()) << what << ", frame " << i; });
  }
}

TEST(PersonTracker, RejectsBadInput)
{
  const Camera cam = tracker_scene::test_camera();
  TrackerParams p;
  p.confirm_frames = 0;
  EXPECT_THROW(PersonTracker(cam, p), std::invalid_argument);
  p = {};
  p.image_cost = -1;
  EXPECT_THROW(PersonTracker(cam, p), std::invalid_argument);
  p = {};
  p.kalman.measurement_m = -1;
  EXPECT_THROW(PersonTracker(cam, p), std::invalid_argument);
  for (const double seconds : {0.0, -1.0, std::nan(""), HUGE_VAL}) {
    p = {};
    p.drop_seconds = seconds;
    EXPECT_THROW(PersonTracker(cam, p), std::invalid_argument) << seconds;
  }
  p = {};
  p.drop_frames = -1;
  EXPECT_THROW(PersonTracker(cam, p), std::invalid_argument);
  PersonTracker tracker(cam);
  const cv::Mat mask = cv::Mat::zeros(480, 640, CV_8U);
  tracker.update(mask, 1, {}, 1.0);
  EXPECT_THROW(tracker.update(mask, 1, {}, 1.0), std::invalid_argument); // time must increase
  EXPECT_THROW(tracker.update(mask, 1, {}, 0.5), std::invalid_argument);
  EXPECT_THROW(tracker.update(mask, 1, {}, std::nan("")), std::invalid_argument);
  EXPECT_THROW(tracker.update(cv::Mat::zeros(480, 640, CV_16U), 1, {}, 2.0), std::invalid_argument);
  tracker.reset();
  EXPECT_NO_THROW(tracker.update(mask, 1, {}, 0.0)); // after a reset time may start again
}

TEST(PersonTracker, ASmallPersonAFewPixelsShorterKeepsTheirFeet)
{
  // A person 30 px tall (35 m away) whose box comes out 2 px shorter after a while (0.13 m: a
  // blurred mask, a runner's bent knees), feet on the ground all along. That is not a lost
  // foot at this size: the ground position stays the feet's. Counted in metres alone (0 px),
  // the shorter box would be taken for lost feet and the person put under the head, metres
  // closer.
  const Camera cam = tracker_scene::test_camera();
  auto ground_error = [&](double short_px) {
    TrackerParams p;
    p.short_detection_px = short_px;
    PersonTracker tracker(cam, p);
    Scene scene(cam, 1.0);
    auto at = [](double t) { return Eigen::Vector2d(-3 + 1.3 * t, 35); };
    double worst = 0;
    run(
        tracker, scene, 100,
        [&](Scene &s, double t) { s.person(at(t).x(), at(t).y(), t < 60 / kFps ? 1.75 : 1.62); },
        [&](int i, double t) {
          if (i < 70)
            return;
          ASSERT_EQ(tracker.tracks().size(), 1u) << "frame " << i;
          worst = std::max(worst, (tracker.tracks()[0].ground - at(t)).norm());
        });
    return worst;
  };
  const double kept = ground_error(3.0), under_head = ground_error(0.0);
  std::printf("person 30 px tall, box 2 px shorter: worst ground error %.2f m (3 px), %.2f m "
              "(0 px)\n",
              kept, under_head);
  EXPECT_LT(kept, 0.5);
  EXPECT_GT(under_head, 1.0);
  TrackerParams bad;
  bad.short_detection_px = -1;
  EXPECT_THROW(PersonTracker(cam, bad), std::invalid_argument);
}
