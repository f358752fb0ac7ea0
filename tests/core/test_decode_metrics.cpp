// SPDX-License-Identifier: LGPL-2.1-or-later
// Decoding scores on hand-made truth and decoded sequences whose scores are counted by hand:
// exclusion windows around mode changes, each track's first second, visibility, the confusion
// matrix, the circular phase error (15 vs 0 is one phase) and its quantiles.
#include "locomotion/decode_metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

using namespace locomotion;

namespace
{

TruthTrack person(int id, Mode mode, int phase, Eigen::Vector2d ground, double visible = 1.0)
{
  TruthTrack t;
  t.id = id;
  t.mode = mode;
  t.phase = mode == Mode::Stand ? 0 : phase;
  t.state = state_of(mode, t.phase);
  t.ground = ground;
  t.height = 1.75;
  t.visible = visible;
  return t;
}

std::vector<TruthFrame> empty_frames(int n)
{
  std::vector<TruthFrame> frames(static_cast<size_t>(n));
  for (int f = 0; f < n; ++f)
    frames[size_t(f)].frame = f;
  return frames;
}

} // namespace

TEST(DecodeMetrics, PhaseErrorIsCircular)
{
  EXPECT_EQ(phase_error(15, 0), 1);
  EXPECT_EQ(phase_error(0, 15), 1);
  EXPECT_EQ(phase_error(3, 11), 8);
  EXPECT_EQ(phase_error(2, 13), 5);
  EXPECT_EQ(phase_error(7, 7), 0);
}

TEST(DecodeMetrics, QuantilesInterpolateBetweenOrderStatistics)
{
  EXPECT_DOUBLE_EQ(quantile({4, 1, 3, 2}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(quantile({3, 1, 2}, 0.5), 2.0);
  EXPECT_DOUBLE_EQ(quantile({0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10}, 0.9), 9.0);
  EXPECT_DOUBLE_EQ(quantile({0, 10}, 0.9), 9.0);
  EXPECT_DOUBLE_EQ(quantile({}, 0.5), 0.0);
}

// One person walks frames 0-19 and runs 20-39 at 10 fps; the decoder (its own track id) gets the
// walk right, then the run: exact 22-27, one phase behind 28-33 (truth 0 decoded as 15 at frame
// 32), "walk" 34-38 and "stand" 39. Not scored: frames 0-9 (first second), 19-21 (±0.15 s of the
// change at 20). Scored: 9 walk + 18 run frames.
TEST(DecodeMetrics, CountsConfusionAndPhaseByHand)
{
  auto truth = empty_frames(40), decoded = empty_frames(40);
  const Eigen::Vector2d at(1.0, 5.0);
  for (int f = 0; f < 40; ++f) {
    const Mode m = f < 20 ? Mode::Walk : Mode::Run;
    const int phase = f % 16;
    truth[size_t(f)].tracks.push_back(person(1, m, phase, at));
    Mode dm = m;
    int dphase = phase;
    if (f >= 28 && f <= 33)
      dphase = (phase + 15) % 16;
    if (f >= 34 && f <= 38)
      dm = Mode::Walk;
    if (f == 39)
      dm = Mode::Stand;
    decoded[size_t(f)].tracks.push_back(person(7, dm, dphase, at + Eigen::Vector2d(0.2, -0.1)));
  }
  DecodeScoreParams p;
  p.fps = 10;
  const DecodeScores s = score_decoding(truth, decoded, p);
  EXPECT_EQ(s.scored, 27);
  EXPECT_EQ(s.unmatched, 0);
  EXPECT_EQ(s.confusion[0][0], 9);  // walk as walk
  EXPECT_EQ(s.confusion[1][1], 12); // run as run
  EXPECT_EQ(s.confusion[1][0], 5);  // run as walk
  EXPECT_EQ(s.confusion[1][2], 1);  // run as stand
  EXPECT_EQ(s.confusion[0][1] + s.confusion[0][2] + s.confusion[2][0] + s.confusion[2][1] +
                s.confusion[2][2],
            0);
  EXPECT_DOUBLE_EQ(s.mode_accuracy, 21.0 / 27.0);
  // Phase: 9 + 6 exact, 6 one off (sorted: 15 zeros, 6 ones).
  EXPECT_EQ(s.phase.count, 21);
  EXPECT_DOUBLE_EQ(s.phase.median, 0.0);
  EXPECT_DOUBLE_EQ(s.phase.p90, 1.0); // position 0.9 * 20 = 18 is a one
  EXPECT_DOUBLE_EQ(s.phase.exact, 15.0 / 21.0);
  EXPECT_DOUBLE_EQ(s.phase.within1, 1.0);
}

// At 25 fps a 0.3 s window leaves out the change frame and 3 frames either side (3.75 frames).
TEST(DecodeMetrics, ChangeWindowLeavesOutSevenFramesAt25Fps)
{
  auto truth = empty_frames(100);
  for (int f = 0; f < 100; ++f)
    truth[size_t(f)].tracks.push_back(
        person(3, f < 50 ? Mode::Walk : Mode::Stand, f % 16, Eigen::Vector2d(0, 4)));
  DecodeScoreParams p;
  p.skip_first_s = 0;
  const DecodeScores s = score_decoding(truth, truth, p);
  EXPECT_EQ(s.scored, 93);
  EXPECT_DOUBLE_EQ(s.mode_accuracy, 1.0);
  EXPECT_EQ(s.confusion[0][0], 47); // frames 0-46
  EXPECT_EQ(s.confusion[2][2], 46); // frames 54-99
  EXPECT_EQ(s.phase.count, 47);
  EXPECT_DOUBLE_EQ(s.phase.exact, 1.0);
}

// A track's first second is left out per decoded id: a second id taking over the same person at
// frame 15 (10 fps) is scored from frame 25 only.
TEST(DecodeMetrics, FirstSecondOfEveryDecodedTrackIsNotScored)
{
  auto truth = empty_frames(30), decoded = empty_frames(30);
  for (int f = 0; f < 30; ++f) {
    truth[size_t(f)].tracks.push_back(person(1, Mode::Walk, f % 16, Eigen::Vector2d(2, 6)));
    decoded[size_t(f)].tracks.push_back(
        person(f < 15 ? 1 : 2, Mode::Walk, f % 16, Eigen::Vector2d(2, 6)));
  }
  DecodeScoreParams p;
  p.fps = 10;
  const DecodeScores s = score_decoding(truth, decoded, p);
  EXPECT_EQ(s.scored, 10); // 10-14 and 25-29
  EXPECT_EQ(s.unmatched, 0);
}

// Person 1 (visible) is tracked for frames 0-9, then the decoded track is 1.5 m off (too far to
// match); person 2 is mostly hidden and never scored, though a track sits on it; person 3 walks
// beside person 1, and the decoder's tracks, listed in the other order, match by distance.
TEST(DecodeMetrics, UnmatchedVisibilityAndMatchingByDistance)
{
  auto truth = empty_frames(20), decoded = empty_frames(20);
  const Eigen::Vector2d a(0, 5), b(6, 5), c(0.8, 5);
  for (int f = 0; f < 20; ++f) {
    auto &tf = truth[size_t(f)].tracks;
    tf.push_back(person(1, Mode::Walk, 4, a));
    tf.push_back(person(2, Mode::Run, 4, b, 0.3));
    tf.push_back(person(3, Mode::Run, 9, c));
    auto &df = decoded[size_t(f)].tracks;
    df.push_back(person(12, Mode::Run, 9, c + Eigen::Vector2d(0.1, 0)));
    df.push_back(person(11, Mode::Walk, 4,
                        f < 10 ? a + Eigen::Vector2d(-0.2, 0) : a + Eigen::Vector2d(-1.5, 0)));
    df.push_back(person(13, Mode::Stand, 0, b));
  }
  DecodeScoreParams p;
  p.fps = 10;
  p.skip_first_s = 0;
  const DecodeScores s = score_decoding(truth, decoded, p);
  EXPECT_EQ(s.scored, 30); // person 1: frames 0-9; person 3: all 20
  EXPECT_EQ(s.unmatched, 10);
  EXPECT_EQ(s.confusion[0][0], 10);
  EXPECT_EQ(s.confusion[1][1], 20);
  EXPECT_EQ(s.confusion[1][2], 0) << "the hidden person is not scored";
  EXPECT_DOUBLE_EQ(s.mode_accuracy, 1.0);
  EXPECT_DOUBLE_EQ(s.phase.exact, 1.0);
}

TEST(DecodeMetrics, MatchPrefersTheSameIdOnTies)
{
  TruthFrame t, d;
  t.tracks = {person(1, Mode::Walk, 0, Eigen::Vector2d(0, 0)),
              person(2, Mode::Walk, 0, Eigen::Vector2d(0, 0))};
  d.tracks = {person(2, Mode::Walk, 0, Eigen::Vector2d(0, 0)),
              person(1, Mode::Walk, 0, Eigen::Vector2d(0, 0))};
  AssignmentSolver solver;
  const auto m = match_tracks(t, d, 1.0, solver);
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[0], 1);
  EXPECT_EQ(m[1], 0);
}

TEST(DecodeMetrics, NoTracksScoresNothing)
{
  const DecodeScores s = score_decoding(empty_frames(5), empty_frames(5));
  EXPECT_EQ(s.scored, 0);
  EXPECT_EQ(s.unmatched, 0);
  EXPECT_EQ(s.phase.count, 0);
}

TEST(DecodeMetrics, RejectsMissingFramesOtherNumberingAndBadParameters)
{
  auto truth = empty_frames(10);
  auto shorter = empty_frames(9);
  try {
    score_decoding(truth, shorter);
    FAIL() << "no exception for a decoded file missing a frame";
  } catch (const std::invalid_argument &e) {
    EXPECT_NE(std::string(e.what()).find("frame 9 is missing"), std::string::npos) << e.what();
  }
  auto shifted = empty_frames(10);
  for (auto &f : shifted)
    ++f.frame;
  try {
    score_decoding(truth, shifted);
    FAIL() << "no exception for frames numbered from 1";
  } catch (const std::invalid_argument &e) {
    EXPECT_NE(std::string(e.what()).find("frame 0 in the truth but frame 1"), std::string::npos)
        << e.what();
  }
  DecodeScoreParams p;
  p.fps = 0;
  EXPECT_THROW(score_decoding(truth, truth, p), std::invalid_argument);
  p = {};
  p.match_distance_m = -1;
  EXPECT_THROW(score_decoding(truth, truth, p), std::invalid_argument);
  p = {};
  p.change_window_s = NAN;
  EXPECT_THROW(score_decoding(truth, truth, p), std::invalid_argument);
}

// A walker at 1.5 cycles per second (180 steps per minute) for 4 s at 25 fps: decoded cadence
// scored against the true one, measured from the true phase once half a second of it has come.
TEST(DecodeMetrics, CadenceAgainstTheTruePhase)
{
  const double fps = 25;
  std::vector<TruthFrame> truth = empty_frames(100), decoded = empty_frames(100);
  for (int f = 0; f < 100; ++f) {
    TruthTrack t = person(1, Mode::Walk, 0, {0, 5});
    t.phi = std::fmod(1.5 * f / fps, 1.0);
    t.phase = int(t.phi * 16);
    t.state = state_of(Mode::Walk, t.phase);
    truth[size_t(f)].tracks.push_back(t);
    TruthTrack d = t;
    d.id = 7;
    // Right (within 10 %) in the first half, 20 % fast in the second.
    d.cadence = f < 50 ? 185.0 : 216.0;
    decoded[size_t(f)].tracks.push_back(d);
  }
  DecodeScoreParams p;
  p.fps = fps;
  const DecodeScores s = score_decoding(truth, decoded, p);
  // Scored from frame 25 (the track's first second); the true cadence is known by then.
  EXPECT_EQ(s.cadence.count, 75);
  EXPECT_NEAR(s.cadence.within10, 25.0 / 75.0, 1e-12);
  EXPECT_NEAR(s.cadence.median_error, 36.0, 1e-6);
  // A decoded file without cadence (the truth itself) scores none.
  EXPECT_EQ(score_decoding(truth, truth, p).cadence.count, 0);
}
