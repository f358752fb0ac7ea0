// SPDX-License-Identifier: LGPL-2.1-or-later
// The state-timeline picture: its size, the decoded curve at the rows of the given states in the
// track's colour, the matched truth in grey underneath, one panel per track, and clear errors.
#include "locomotion/timeline_plot.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>

using namespace locomotion;

namespace
{

TruthTrack track(int id, int state, Eigen::Vector2d ground)
{
  TruthTrack t;
  t.id = id;
  t.state = state;
  t.mode = mode_of(state);
  t.phase = phase_of(state);
  t.ground = ground;
  return t;
}

// Walk phases 0..15 (frames 0-15), run phases 16..31 as states (16-25), then standing (26-29).
int state_at(int f)
{
  return f < 16 ? f : f < 26 ? kPhases + (f - 16) : kStandState;
}

std::vector<TruthFrame> one_walker(int id, int frames)
{
  std::vector<TruthFrame> seq(static_cast<size_t>(frames));
  for (int f = 0; f < frames; ++f) {
    seq[size_t(f)].frame = f;
    seq[size_t(f)].tracks.push_back(track(id, state_at(f), Eigen::Vector2d(0.1 * f, 5)));
  }
  return seq;
}

bool has_colour(const cv::Mat &img, int x, int y, const cv::Scalar &c)
{
  const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
  return p[0] == c[0] && p[1] == c[1] && p[2] == c[2];
}

} // namespace

TEST(Timeline, CurveSitsOnTheRowsOfTheGivenStates)
{
  TimelineOptions o;
  o.width = 1000;
  o.panel_height = 500;
  const TimelinePlot plot = plot_timeline(one_walker(4, 30), {}, o);
  ASSERT_EQ(plot.image.cols, 1000);
  ASSERT_EQ(plot.image.rows, 500);
  ASSERT_EQ(plot.image.type(), CV_8UC3);
  ASSERT_EQ(plot.panels.size(), 1u);
  const TimelinePanel &p = plot.panels[0];
  EXPECT_EQ(p.track_id, 4);
  EXPECT_EQ(p.first_frame, 0);
  EXPECT_EQ(p.last_frame, 29);
  EXPECT_TRUE(cv::Rect(0, 0, 1000, 500).contains(p.plot.tl()));
  EXPECT_LT(p.y_of(kStandState), p.y_of(0)) << "states grow upwards";
  const cv::Scalar c = timeline_track_colour(4);
  for (int f = 0; f < 30; ++f) {
    const int x = p.x_of(f), y = p.y_of(state_at(f));
    EXPECT_TRUE(has_colour(plot.image, x, y, c)) << "frame " << f << " state " << state_at(f);
    // In the middle of the frame's column the curve is only at its own row (±2 px, the width).
    for (int row = p.plot.y; row < p.plot.br().y; ++row) {
      if (std::abs(row - y) > 2) {
        ASSERT_FALSE(has_colour(plot.image, x, row, c))
            << "frame " << f << ": curve colour at row " << row << ", expected only near " << y;
      }
    }
  }
}

TEST(Timeline, TruthIsDrawnInGreyUnderneathAndPanelsStackPerTrack)
{
  // Two people 3 m apart; the decoder calls everyone standing, the truth walks and runs. The
  // decoded ids differ from the truth's, so truth is found by ground distance.
  auto truth = one_walker(1, 30);
  std::vector<TruthFrame> decoded(30);
  for (int f = 0; f < 30; ++f) {
    truth[size_t(f)].tracks.push_back(track(2, 5, Eigen::Vector2d(0.1 * f, 8)));
    decoded[size_t(f)].frame = f;
    decoded[size_t(f)].tracks.push_back(track(20, kStandState, Eigen::Vector2d(0.1 * f, 8.2)));
    if (f >= 10)
      decoded[size_t(f)].tracks.push_back(
          track(10, kStandState, Eigen::Vector2d(0.1 * f + 0.3, 5)));
  }
  TimelineOptions o;
  o.width = 900;
  o.panel_height = 400;
  const TimelinePlot plot = plot_timeline(decoded, truth, o);
  ASSERT_EQ(plot.image.rows, 800);
  ASSERT_EQ(plot.panels.size(), 2u);
  EXPECT_EQ(plot.panels[0].track_id, 10);
  EXPECT_EQ(plot.panels[0].first_frame, 10);
  EXPECT_EQ(plot.panels[1].track_id, 20);
  EXPECT_GE(plot.panels[1].plot.y, 400) << "second panel below the first";
  const TimelinePanel &p10 = plot.panels[0], &p20 = plot.panels[1];
  for (int f = 10; f < 30; ++f) {
    // From frame 26 person 1 stands too: the truth lies hidden under the decoded curve.
    if (f < 26) {
      EXPECT_TRUE(has_colour(plot.image, p10.x_of(f), p10.y_of(state_at(f)), truth_colour()))
          << "truth of track 10 (person 1) at frame " << f;
    }
    EXPECT_TRUE(
        has_colour(plot.image, p10.x_of(f), p10.y_of(kStandState), timeline_track_colour(10)));
  }
  for (int f = 0; f < 30; ++f)
    EXPECT_TRUE(has_colour(plot.image, p20.x_of(f), p20.y_of(5), truth_colour()))
        << "truth of track 20 (person 2, state 5) at frame " << f;

  o.track = 20;
  const TimelinePlot one = plot_timeline(decoded, truth, o);
  ASSERT_EQ(one.panels.size(), 1u);
  EXPECT_EQ(one.image.rows, 400);

  // Only the longest-lived track: 20 (30 frames) over 10 (20 frames).
  o.track.reset();
  o.longest = 1;
  const TimelinePlot longest = plot_timeline(decoded, truth, o);
  ASSERT_EQ(longest.panels.size(), 1u);
  EXPECT_EQ(longest.panels[0].track_id, 20);
}

TEST(Timeline, RejectsEmptyInputAndUnknownTracksClearly)
{
  EXPECT_THROW(plot_timeline({}), std::invalid_argument);
  std::vector<TruthFrame> no_tracks(5);
  try {
    plot_timeline(no_tracks);
    FAIL() << "no exception for frames without tracks";
  } catch (const std::invalid_argument &e) {
    EXPECT_NE(std::string(e.what()).find("no tracks"), std::string::npos) << e.what();
  }
  TimelineOptions o;
  o.track = 9;
  try {
    plot_timeline(one_walker(4, 10), {}, o);
    FAIL() << "no exception for a track that is not there";
  } catch (const std::invalid_argument &e) {
    EXPECT_NE(std::string(e.what()).find("the tracks are 4"), std::string::npos) << e.what();
  }
  EXPECT_THROW(plot_timeline(one_walker(4, 10), one_walker(4, 9)), std::invalid_argument);
  o = {};
  o.panel_height = 50;
  EXPECT_THROW(plot_timeline(one_walker(4, 10), {}, o), std::invalid_argument);
}

// Issue 17: --panel-height 100000 allocated gigabytes before the PNG encoder gave up. Sizes past
// the limits are refused before anything is allocated, saying what to change.
TEST(Timeline, RefusesPicturesTooLargeBeforeAllocating)
{
  TimelineOptions o;
  o.panel_height = 100000;
  try {
    plot_timeline(one_walker(4, 10), {}, o);
    FAIL() << "no exception for a 100000 px panel";
  } catch (const std::invalid_argument &e) {
    EXPECT_NE(std::string(e.what()).find("at most 32767 px"), std::string::npos) << e.what();
  }
  o = {};
  o.width = 1000000;
  EXPECT_THROW(plot_timeline(one_walker(4, 10), {}, o), std::invalid_argument);
  // 60 tracks of 560 px: 33600 rows, too many; the message says how to draw fewer.
  std::vector<TruthFrame> crowd(10);
  for (int f = 0; f < 10; ++f) {
    crowd[size_t(f)].frame = f;
    for (int id = 0; id < 60; ++id)
      crowd[size_t(f)].tracks.push_back(track(id, f, Eigen::Vector2d(id, 5)));
  }
  o = {};
  try {
    plot_timeline(crowd, {}, o);
    FAIL() << "no exception for 60 panels";
  } catch (const std::invalid_argument &e) {
    EXPECT_NE(std::string(e.what()).find("--longest"), std::string::npos) << e.what();
  }
  o.longest = 10;
  EXPECT_EQ(plot_timeline(crowd, {}, o).image.rows, 10 * 560);
}

// Issue 17: frame numbers near INT_MAX overflowed the tick loop and the column edges (UBSan);
// now the curve is drawn there as anywhere.
TEST(Timeline, FramesNearTheEndOfIntRangeAreDrawn)
{
  const int last = std::numeric_limits<int>::max();
  std::vector<TruthFrame> seq = one_walker(4, 30);
  for (TruthFrame &f : seq)
    f.frame = last - 29 + f.frame;
  TimelineOptions o;
  o.width = 1000;
  o.panel_height = 500;
  const TimelinePlot plot = plot_timeline(seq, {}, o);
  ASSERT_EQ(plot.panels.size(), 1u);
  const TimelinePanel &p = plot.panels[0];
  EXPECT_EQ(p.first_frame, last - 29);
  EXPECT_EQ(p.last_frame, last);
  const cv::Scalar c = timeline_track_colour(4);
  for (int k = 0; k < 30; ++k) {
    const int x = p.x_of(last - 29 + k);
    EXPECT_TRUE(p.plot.contains(cv::Point(x, p.plot.y))) << "frame " << k;
    EXPECT_TRUE(has_colour(plot.image, x, p.y_of(state_at(k)), c)) << "frame " << k;
  }
}
