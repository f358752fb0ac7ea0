// SPDX-License-Identifier: LGPL-2.1-or-later
// Tracking scores on hand-made sequences whose MOTA and IDF1 are known.
#include "locomotion/track_metrics.hpp"

#include <gtest/gtest.h>

using namespace locomotion;

namespace
{

// n frames of one truth person walking along +X at 1 m per 10 frames.
std::vector<TruthFrame> one_walker(int n, double visible = 1.0)
{
  std::vector<TruthFrame> t(static_cast<size_t>(n));
  for (int f = 0; f < n; ++f) {
    t[f].frame = f;
    TruthTrack k;
    k.id = 1;
    k.ground = {0.1 * f, 5.0};
    k.height = 1.7;
    k.speed = 1.0;
    k.visible = visible;
    t[f].tracks.push_back(k);
  }
  return t;
}

ObservedTrack seen(int id, double x, double y = 5.0)
{
  ObservedTrack o;
  o.id = id;
  o.ground = {x, y};
  o.height = 1.75;
  o.speed = 1.1;
  return o;
}

} // namespace

TEST(TrackMetrics, PerfectTrackingScoresOne)
{
  const auto truth = one_walker(20);
  std::vector<std::vector<ObservedTrack>> obs(20);
  for (int f = 0; f < 20; ++f)
    obs[f].push_back(seen(7, 0.1 * f + 0.2));
  const TrackingScores s = score_tracking(truth, obs);
  EXPECT_EQ(s.truths, 20);
  EXPECT_EQ(s.misses + s.false_positives + s.id_switches, 0);
  EXPECT_DOUBLE_EQ(s.mota, 1.0);
  EXPECT_DOUBLE_EQ(s.idf1, 1.0);
  EXPECT_NEAR(s.median_ground_error_m, 0.2, 1e-9);
  EXPECT_NEAR(s.median_speed_error_mps, 0.1, 1e-9);
  EXPECT_NEAR(s.median_height_error_m, 0.05, 1e-9);
}

TEST(TrackMetrics, IdSwitchHalfwayHalvesIdf1)
{
  const auto truth = one_walker(20);
  std::vector<std::vector<ObservedTrack>> obs(20);
  for (int f = 0; f < 20; ++f)
    obs[f].push_back(seen(f < 10 ? 3 : 4, 0.1 * f));
  const TrackingScores s = score_tracking(truth, obs);
  EXPECT_EQ(s.id_switches, 1);
  EXPECT_NEAR(s.mota, 1.0 - 1.0 / 20, 1e-12);
  EXPECT_NEAR(s.idf1, 0.5, 1e-12);
}

TEST(TrackMetrics, MissesFalsePositivesAndDontCare)
{
  const auto truth = one_walker(10);
  std::vector<std::vector<ObservedTrack>> obs(10);
  for (int f = 0; f < 10; ++f) {
    if (f >= 2) // missed in frames 0 and 1
      obs[f].push_back(seen(1, 0.1 * f));
    if (f == 5) // a ghost far from anyone
      obs[f].push_back(seen(9, 20.0, 20.0));
  }
  TrackingScores s = score_tracking(truth, obs);
  EXPECT_EQ(s.misses, 2);
  EXPECT_EQ(s.false_positives, 1);
  EXPECT_NEAR(s.mota, 1.0 - 3.0 / 10, 1e-12);
  EXPECT_NEAR(s.idf1, 2.0 * 8 / (10 + 9), 1e-12);
  // Skipped frames are not scored.
  TrackingScoreParams p;
  p.skip_frames = 2;
  s = score_tracking(truth, obs, p);
  EXPECT_EQ(s.misses, 0);
  EXPECT_EQ(s.frames, 8);
  // A hardly visible person is neither missed nor a false positive when tracked.
  const auto hidden = one_walker(10, 0.2);
  s = score_tracking(hidden, obs);
  EXPECT_EQ(s.truths, 0);
  EXPECT_EQ(s.misses, 0);
  EXPECT_EQ(s.false_positives, 1); // only the ghost
}

TEST(TrackMetrics, FarTrackDoesNotMatch)
{
  const auto truth = one_walker(5);
  std::vector<std::vector<ObservedTrack>> obs(5);
  for (int f = 0; f < 5; ++f)
    obs[f].push_back(seen(1, 0.1 * f + 1.5));
  const TrackingScores s = score_tracking(truth, obs);
  EXPECT_EQ(s.misses, 5);
  EXPECT_EQ(s.false_positives, 5);
  EXPECT_THROW(score_tracking(truth, {}), std::invalid_argument);
}
