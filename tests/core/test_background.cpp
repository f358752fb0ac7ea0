// SPDX-License-Identifier: LGPL-2.1-or-later
// Background subtraction on synthetic scenes whose foreground is known exactly.
#include "locomotion/background.hpp"
#include "../common/test_images.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <functional>
#include <random>

using namespace locomotion;
using loco_test_images::make_background;

namespace
{

// Per-frame sensor noise on top of the background.
void add_noise(cv::Mat &frame, std::mt19937 &rng)
{
  cv::Mat n(frame.size(), CV_16SC3);
  cv::randn(n, 0, 2.0);
  cv::Mat f16;
  frame.convertTo(f16, CV_16SC3);
  f16 += n;
  f16.convertTo(frame, CV_8UC3);
  (void)rng;
}

double iou(const cv::Mat &mask, const cv::Rect &r)
{
  return loco_test_images::mask_iou(mask, r);
}

} // namespace

TEST(BackgroundSubtractor, MovingSquareIsForeground)
{
  const cv::Size size(160, 120);
  const cv::Mat bg = make_background(size);
  std::mt19937 rng(7);
  BackgroundSubtractor sub;
  cv::Mat mask;
  std::vector<Blob> blobs;
  cv::Rect square;
  for (int i = 0; i < 80; ++i) {
    cv::Mat frame = bg.clone();
    if (i >= 40) {
      square = cv::Rect(10 + 2 * (i - 40), 40, 24, 24);
      frame(square).setTo(cv::Scalar(20, 200, 30));
    }
    add_noise(frame, rng);
    sub.apply(frame, mask, blobs);
  }
  EXPECT_GE(iou(mask, square), 0.8);
  ASSERT_EQ(blobs.size(), 1u);
  EXPECT_NEAR(blobs[0].box.x, square.x, 2);
  EXPECT_NEAR(blobs[0].box.width, square.width, 3);
  EXPECT_NEAR(blobs[0].area, square.area(), square.area() * 0.2);
}

TEST(BackgroundSubtractor, ShadowIsNotForeground)
{
  const cv::Size size(160, 120);
  const cv::Mat bg = make_background(size);
  std::mt19937 rng(3);
  BackgroundParams p;
  p.detect_shadows = true;
  BackgroundSubtractor sub(p);
  cv::Mat mask;
  std::vector<Blob> blobs;
  // A shadow that moves as a walker's does darkens the background by one factor on every
  // channel (a still one would be learned into the background, as it should be).
  cv::Rect shadow;
  auto darken = [&](cv::Mat &frame, int i) {
    shadow = cv::Rect(20 + 4 * (i - 40), 30, 40, 40);
    cv::Mat roi = frame(shadow);
    roi.convertTo(roi, -1, 0.65, 0);
  };
  for (int i = 0; i < 60; ++i) {
    cv::Mat frame = bg.clone();
    if (i >= 40)
      darken(frame, i);
    add_noise(frame, rng);
    sub.apply(frame, mask, blobs);
  }
  const double fg = cv::countNonZero(mask(shadow) == kMaskForeground);
  EXPECT_LT(fg / shadow.area(), 0.05);
  EXPECT_TRUE(blobs.empty());

  // Without shadow detection the same region is foreground.
  p.detect_shadows = false;
  BackgroundSubtractor plain(p);
  for (int i = 0; i < 60; ++i) {
    cv::Mat frame = bg.clone();
    if (i >= 40)
      darken(frame, i);
    add_noise(frame, rng);
    plain.apply(frame, mask, blobs);
  }
  EXPECT_GE(iou(mask, shadow), 0.8);
}

namespace
{

// Foreground fraction of a 40 × 40 region moving over the textured ground, darkened by paint.
double moving_region_foreground(const BackgroundParams &p,
                                const std::function<void(cv::Mat &)> &paint,
                                const cv::Mat &bg = loco_test_images::textured_ground({160, 120}),
                                unsigned seed = 4)
{
  std::mt19937 rng(seed);
  BackgroundSubtractor sub(p);
  cv::Mat mask;
  std::vector<Blob> blobs;
  cv::Rect region;
  for (int i = 0; i < 60; ++i) {
    cv::Mat frame = bg.clone();
    if (i >= 40) {
      region = cv::Rect(20 + 4 * (i - 40), 30, 40, 40);
      cv::Mat roi = frame(region);
      paint(roi);
    }
    add_noise(frame, rng);
    sub.apply(frame, mask, blobs);
  }
  return cv::countNonZero(mask(region) == kMaskForeground) / double(region.area());
}

} // namespace

TEST(BackgroundSubtractor, ClothesThatHideTheGroundsTextureAreNotShadow)
{
  // A shadow darkens the ground to 0.6 and its tiles still show; cloth of the same colour and
  // brightness (0.6 of the mean ground) hides them. MOG2 alone takes both for shadow.
  auto shadow = [](cv::Mat &roi) { roi.convertTo(roi, -1, 0.6, 0); };
  auto cloth = [](cv::Mat &roi) {
    roi.setTo(cv::Scalar(0.6 * 130 * 0.95, 0.6 * 130, 0.6 * 130 * 1.05));
  };
  const BackgroundParams with_test;
  BackgroundParams without_test;
  without_test.shadow_min_correlation = 0;
  EXPECT_LT(moving_region_foreground(with_test, shadow), 0.05);
  // All of the cloth but about half a window along its edges, where the window sees ground too.
  EXPECT_GT(moving_region_foreground(with_test, cloth), 0.7);
  EXPECT_LT(moving_region_foreground(without_test, cloth), 0.1);
  // On a flat ground the two cannot be told apart: the pixel stays shadow.
  BackgroundParams demanding;
  demanding.shadow_min_texture = 20;
  EXPECT_LT(moving_region_foreground(demanding, cloth), 0.1);

  BackgroundParams bad = with_test;
  bad.shadow_window = 4;
  EXPECT_THROW(BackgroundSubtractor{bad}, std::invalid_argument);
  bad = with_test;
  bad.shadow_min_correlation = 1.5;
  EXPECT_THROW(BackgroundSubtractor{bad}, std::invalid_argument);
}

TEST(BackgroundSubtractor, KnnFindsTheSquareToo)
{
  const cv::Size size(160, 120);
  const cv::Mat bg = make_background(size);
  std::mt19937 rng(11);
  BackgroundParams p;
  p.method = BackgroundMethod::Knn;
  p.var_threshold = 400;
  BackgroundSubtractor sub(p);
  cv::Mat mask;
  std::vector<Blob> blobs;
  cv::Rect square;
  for (int i = 0; i < 80; ++i) {
    cv::Mat frame = bg.clone();
    if (i >= 40) {
      square = cv::Rect(100 - 2 * (i - 40), 50, 20, 30);
      frame(square).setTo(cv::Scalar(240, 240, 240));
    }
    add_noise(frame, rng);
    sub.apply(frame, mask, blobs);
  }
  EXPECT_GE(iou(mask, square), 0.8);
}

TEST(BackgroundSubtractor, KnnMasksDoNotDependOnTheThreadsRandomState)
{
  // OpenCV's KNN replaces its samples at random, from cv::theRNG(), one generator per thread. A
  // stream's masks must not depend on what else its thread drew: a GStreamer streaming thread
  // from a pool may have served other streams before, or serve two in turn.
  const cv::Size size(160, 120);
  const cv::Mat bg = make_background(size);
  std::mt19937 rng(3);
  std::vector<cv::Mat> frames;
  for (int i = 0; i < 120; ++i) {
    cv::Mat frame = bg.clone();
    if (i >= 30)
      frame(cv::Rect(10 + i % 90, 40, 20, 30)).setTo(cv::Scalar(240, 240, 240));
    add_noise(frame, rng);
    frames.push_back(frame);
  }
  BackgroundParams p;
  p.method = BackgroundMethod::Knn;
  p.var_threshold = 400;
  p.history = 20; // short update periods: KNN draws new sample slots every few frames
  auto run = [&](bool other_draws) {
    BackgroundSubtractor sub(p);
    std::vector<cv::Mat> masks;
    cv::Mat mask, other(16, 16, CV_8U);
    std::vector<Blob> blobs;
    for (size_t i = 0; i < frames.size(); ++i) {
      if (other_draws)
        cv::randu(other, 0, 256); // another stream's draws in between
      if (i >= 60) {
        const std::vector<cv::Rect> held = {{40, 30, 40, 50}};
        sub.apply(frames[i], held, mask, blobs);
      } else {
        sub.apply(frames[i], mask, blobs);
      }
      masks.push_back(mask.clone());
    }
    return masks;
  };
  cv::theRNG().state = 1;
  const auto alone = run(false);
  cv::theRNG().state = 987654321;
  const auto disturbed = run(true);
  for (size_t i = 0; i < frames.size(); ++i)
    ASSERT_EQ(cv::countNonZero(alone[i] != disturbed[i]), 0) << "frame " << i;
  // The thread's own generator is left as it was.
  cv::theRNG().state = 42;
  BackgroundSubtractor sub(p);
  cv::Mat mask;
  std::vector<Blob> blobs;
  for (int i = 0; i < 30; ++i)
    sub.apply(frames[size_t(i)], mask, blobs);
  EXPECT_EQ(cv::theRNG().state, 42u);
}

TEST(BackgroundSubtractor, SmallBlobsAreDropped)
{
  cv::Mat mask = cv::Mat::zeros(50, 50, CV_8U);
  mask(cv::Rect(2, 2, 3, 3)).setTo(255);     // 9 px
  mask(cv::Rect(20, 20, 10, 10)).setTo(255); // 100 px
  std::vector<Blob> blobs;
  cv::Mat l, s, c;
  find_blobs(mask, 20, blobs, l, s, c);
  ASSERT_EQ(blobs.size(), 1u);
  EXPECT_EQ(blobs[0].area, 100);
  EXPECT_EQ(blobs[0].box, cv::Rect(20, 20, 10, 10));
  EXPECT_EQ(cv::countNonZero(mask), 100);
}

TEST(BackgroundSubtractor, SmallBlobsAreDroppedByTheirBottomRowsMinimum)
{
  cv::Mat mask = cv::Mat::zeros(50, 50, CV_8U);
  mask(cv::Rect(2, 2, 3, 3)).setTo(255);   // 9 px, bottom row 4
  mask(cv::Rect(20, 30, 3, 3)).setTo(255); // 9 px, bottom row 32
  std::vector<int> row_min(50, 20);
  for (int y = 25; y < 50; ++y)
    row_min[size_t(y)] = 5;
  std::vector<Blob> blobs;
  cv::Mat l, s, c;
  find_blobs(mask, 20, row_min, blobs, l, s, c);
  ASSERT_EQ(blobs.size(), 1u);
  EXPECT_EQ(blobs[0].box, cv::Rect(20, 30, 3, 3));
  EXPECT_EQ(cv::countNonZero(mask), 9);
  // A table of another length than the mask's rows is not used: the one minimum applies.
  find_blobs(mask, 20, std::vector<int>(10, 5), blobs, l, s, c);
  EXPECT_TRUE(blobs.empty());
}

namespace
{

// The blobs of the last of 40 noisy frames of bg, drawn on by draw(frame, i) (a figure from
// frame 30 on); the last mask into mask_out if given.
std::vector<Blob> last_blobs(BackgroundSubtractor &sub, const cv::Mat &bg,
                             const std::function<void(cv::Mat &, int)> &draw, cv::Mat *mask_out)
{
  std::mt19937 rng(11);
  cv::Mat mask;
  std::vector<Blob> blobs;
  for (int i = 0; i < 40; ++i) {
    cv::Mat frame = bg.clone();
    draw(frame, i);
    add_noise(frame, rng);
    sub.apply(frame, mask, blobs);
  }
  if (mask_out)
    *mask_out = mask.clone();
  return blobs;
}

// A far person's silhouette on a textured background: a body 4 px wide over two legs 2 px
// wide (the part the clean-up's opening erases), bright so that it is never shadow. Returns the
// blobs found in its last frame, after `heights` (if any) were given to the subtractor.
std::vector<Blob> thin_figure_blobs(const std::vector<float> *heights, cv::Mat *mask_out = nullptr)
{
  BackgroundSubtractor sub; // morph_size 3, min_blob_area 50
  if (heights)
    sub.set_person_heights(*heights);
  return last_blobs(
      sub, make_background(cv::Size(160, 120)),
      [](cv::Mat &frame, int i) {
        if (i < 30)
          return;
        const int x = 40 + 2 * (i - 30);
        frame(cv::Rect(x, 50, 4, 12)).setTo(cv::Scalar(240, 240, 250)); // 48 px
        frame(cv::Rect(x - 1, 62, 2, 12)).setTo(cv::Scalar(240, 240, 250));
        frame(cv::Rect(x + 3, 62, 2, 12)).setTo(cv::Scalar(240, 240, 250));
      },
      mask_out);
}

} // namespace

TEST(BackgroundSubtractor, CleanupFitsSmallPeopleWhereTheirHeightIsKnown)
{
  // Without heights the opening erases the legs and the body alone (at most 48 px) is below
  // the 50 px minimum: nothing is left.
  EXPECT_TRUE(thin_figure_blobs(nullptr).empty());
  // People 24 px tall everywhere: too small for a 3 px kernel (12 × 3 = 36 px), so the mask is
  // not opened and the whole figure (96 px) is one blob.
  const std::vector<float> small(120, 24.0f);
  cv::Mat mask;
  const std::vector<Blob> found = thin_figure_blobs(&small, &mask);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].box, cv::Rect(57, 50, 6, 24));
  EXPECT_EQ(found[0].area, 96);
  EXPECT_EQ(cv::countNonZero(mask(cv::Rect(57, 62, 2, 12)) == kMaskForeground), 24); // a leg
  // People 100 px tall: the kernel fits their legs, the clean-up is the usual one.
  const std::vector<float> large(120, 100.0f);
  EXPECT_TRUE(thin_figure_blobs(&large).empty());
  // Heights for another frame size are not used.
  const std::vector<float> other(60, 24.0f);
  EXPECT_TRUE(thin_figure_blobs(&other).empty());
  // A region's size is its bottom row's: a figure whose feet (row 73) stand where people are
  // 100 px tall is opened as usual (its legs erased), though rows above it see smaller people;
  // one whose feet stand where they are 24 px tall keeps its legs.
  const cv::Rect leg(57, 62, 2, 12);
  std::vector<float> rising(120, 24.0f);
  std::fill(rising.begin() + 70, rising.end(), 100.0f);
  thin_figure_blobs(&rising, &mask);
  EXPECT_EQ(cv::countNonZero(mask(leg) == kMaskForeground), 0);
  std::fill(rising.begin() + 70, rising.end(), 24.0f);
  std::fill(rising.begin(), rising.begin() + 70, 100.0f);
  EXPECT_EQ(thin_figure_blobs(&rising, &mask).size(), 1u);
  EXPECT_EQ(cv::countNonZero(mask(leg) == kMaskForeground), 24);
  // People shorter than min_fitted_height (16 px) are noise-sized: the usual clean-up.
  const std::vector<float> tiny(120, 12.0f);
  EXPECT_TRUE(thin_figure_blobs(&tiny).empty());
}

TEST(BackgroundSubtractor, SmallPeopleKeepSmallerRegions)
{
  BackgroundParams p;
  p.morph_size = 0; // the minimum area alone
  p.min_blob_area = 50;
  BackgroundSubtractor sub(p);
  const cv::Size size(160, 120);
  const cv::Mat bg = make_background(size);
  std::mt19937 rng(3);
  cv::Mat mask;
  std::vector<Blob> blobs;
  auto last_blobs = [&](size_t expected) {
    for (int i = 0; i < 40; ++i) {
      cv::Mat frame = bg.clone();
      if (i >= 30)
        frame(cv::Rect(40 + 2 * (i - 30), 50, 5, 8)).setTo(cv::Scalar(240, 240, 250)); // 40 px
      add_noise(frame, rng);
      sub.apply(frame, mask, blobs);
    }
    EXPECT_EQ(blobs.size(), expected);
  };
  last_blobs(0);
  // A person 30 px tall there: 0.05 × 30² = 45 px are needed, the region is too small.
  sub.reset();
  sub.set_person_heights(std::vector<float>(120, 30.0f));
  last_blobs(0);
  // 25 px tall: 32 px are enough (a fifth of such a person's box).
  sub.reset();
  sub.set_person_heights(std::vector<float>(120, 25.0f));
  last_blobs(1);
  // Larger people never raise the minimum above min_blob_area; no heights: as before.
  sub.reset();
  sub.set_person_heights({});
  last_blobs(0);
  BackgroundParams bad;
  bad.small_person_area = -1;
  EXPECT_THROW(BackgroundSubtractor{bad}, std::invalid_argument);
}

TEST(BackgroundSubtractor, SizeChangeResetsTheModel)
{
  BackgroundSubtractor sub;
  cv::Mat mask;
  std::vector<Blob> blobs;
  for (int i = 0; i < 5; ++i)
    sub.apply(make_background({64, 48}), mask, blobs);
  EXPECT_EQ(sub.frames(), 5);
  sub.apply(make_background({80, 60}), mask, blobs);
  EXPECT_EQ(sub.frames(), 1);
  EXPECT_EQ(mask.size(), cv::Size(80, 60));
}

TEST(BackgroundSubtractor, RejectsBadInput)
{
  BackgroundParams no_history;
  no_history.history = 0;
  EXPECT_THROW(BackgroundSubtractor{no_history}, std::invalid_argument);
  BackgroundSubtractor sub;
  cv::Mat mask;
  std::vector<Blob> blobs;
  EXPECT_THROW(sub.apply(cv::Mat(), mask, blobs), std::invalid_argument);
  EXPECT_THROW(sub.apply(cv::Mat(10, 10, CV_32FC1), mask, blobs), std::invalid_argument);
}

namespace
{

// Two squares stop for 600 frames (20 s at 30 fps), one inside a held rectangle and one outside;
// returns the foreground fractions of the held square, the free square, and of the held
// square's place once it has gone.
struct HoldResult {
  double held_fg = 0, free_fg = 0, vacated_fg = 0;
};

HoldResult run_hold_scene(const BackgroundParams &p)
{
  const cv::Size size(160, 120);
  const cv::Mat bg = make_background(size);
  std::mt19937 rng(5);
  BackgroundSubtractor sub(p);
  cv::Mat mask;
  std::vector<Blob> blobs;
  const cv::Rect held_square(20, 40, 24, 30), free_square(100, 40, 24, 30);
  const std::vector<cv::Rect> held{{held_square.x - 4, held_square.y - 4, 32, 38}};
  HoldResult r;
  for (int i = 0; i < 60 + 600 + 30; ++i) {
    cv::Mat frame = bg.clone();
    const bool present = i >= 60 && i < 660;
    if (present) {
      frame(held_square).setTo(cv::Scalar(20, 200, 30));
      frame(free_square).setTo(cv::Scalar(200, 40, 220));
    }
    add_noise(frame, rng);
    // The tracker holds the square while it is there, and lets go when it leaves.
    sub.apply(frame, present ? held : std::vector<cv::Rect>{}, mask, blobs);
    if (i == 659) {
      r.held_fg =
          cv::countNonZero(mask(held_square) == kMaskForeground) / double(held_square.area());
      r.free_fg =
          cv::countNonZero(mask(free_square) == kMaskForeground) / double(free_square.area());
    }
  }
  r.vacated_fg =
      cv::countNonZero(mask(held_square) == kMaskForeground) / double(held_square.area());
  return r;
}

} // namespace

TEST(BackgroundSubtractor, HeldRegionIsNotLearnedMog2)
{
  const HoldResult r = run_hold_scene({});
  EXPECT_GE(r.held_fg, 0.95);
  EXPECT_LE(r.free_fg, 0.05);    // the still square outside the hold is absorbed
  EXPECT_LE(r.vacated_fg, 0.05); // the held place still knows its background
}

TEST(BackgroundSubtractor, HeldRegionIsNotLearnedKnn)
{
  BackgroundParams p;
  p.method = BackgroundMethod::Knn;
  p.var_threshold = 400;
  const HoldResult r = run_hold_scene(p);
  EXPECT_GE(r.held_fg, 0.95);
  EXPECT_LE(r.free_fg, 0.05);
  EXPECT_LE(r.vacated_fg, 0.05);
}

TEST(BackgroundSubtractor, HeldApplyWithoutRectanglesIsThePlainApply)
{
  const cv::Mat bg = make_background({64, 48});
  BackgroundSubtractor a, b;
  cv::Mat ma, mb;
  std::vector<Blob> ba, bb;
  for (int i = 0; i < 20; ++i) {
    cv::Mat frame = bg.clone();
    if (i > 10)
      frame(cv::Rect(5 + i, 10, 12, 12)).setTo(cv::Scalar(0, 0, 255));
    a.apply(frame, ma, ba);
    // A rectangle wholly outside the frame is clipped away.
    b.apply(frame, {cv::Rect(-50, -50, 10, 10)}, mb, bb);
  }
  EXPECT_EQ(cv::countNonZero(ma != mb), 0);
  EXPECT_EQ(a.frames(), b.frames());
}

TEST(BackgroundSubtractor, ShadowThresholdSeparatesDarkClothesFromShadow)
{
  // A moving region at 0.6 of the background's brightness: shadow for OpenCV's tau = 0.5, but
  // foreground once shadows may only be down to 0.7 (dark clothes on a light ground).
  const cv::Mat bg = make_background({160, 120});
  for (double tau : {0.5, 0.7}) {
    BackgroundParams p;
    p.shadow_threshold = tau;
    const double fg = moving_region_foreground(
        p, [](cv::Mat &roi) { roi.convertTo(roi, -1, 0.6, 0); }, bg, 5);
    if (tau < 0.6) {
      EXPECT_LT(fg, 0.05);
    } else {
      EXPECT_GT(fg, 0.8);
    }
  }
  BackgroundParams bad;
  bad.shadow_threshold = 1.0;
  EXPECT_THROW(BackgroundSubtractor{bad}, std::invalid_argument);
}

namespace
{

// A scene that exercises every branch of the mixture: noise, squares that come, stop and go, a
// darker (shadow) copy of the ground, a lighting change that adds modes and prunes old ones, and
// a frame of saturated pixels.
cv::Mat mixture_scene_frame(const cv::Mat &bg, int i, cv::RNG &rng)
{
  cv::Mat frame = bg.clone();
  if (i >= 30 && i < 90)
    frame(cv::Rect(10 + (i - 30) / 2, 20, 20, 24)).setTo(cv::Scalar(20, 200, 30));
  if (i >= 50)
    frame(cv::Rect(60, 50, 16, 16)).setTo(cv::Scalar(200, 60, 220)); // stops and stays
  if (i >= 40 && i < 120) {
    cv::Mat shade = frame(cv::Rect(30, 60, 30, 12));
    shade.convertTo(shade, -1, 0.7);
  }
  if (i >= 70)
    frame(cv::Rect(0, 0, frame.cols, 20)) += cv::Scalar(40, 40, 40);
  if (i == 100)
    frame(cv::Rect(80, 5, 10, 10)).setTo(cv::Scalar(255, 255, 255));
  cv::Mat noise(frame.size(), CV_16SC(frame.channels()));
  rng.fill(noise, cv::RNG::NORMAL, 0, 3);
  cv::Mat wide;
  frame.convertTo(wide, CV_16S);
  wide += noise;
  wide.convertTo(frame, CV_8U);
  return frame;
}

cv::Ptr<cv::BackgroundSubtractorMOG2> opencv_mog2(int history, double var_threshold, bool shadows,
                                                  double tau)
{
  auto m = cv::createBackgroundSubtractorMOG2(history, var_threshold, shadows);
  m->setShadowThreshold(tau);
  return m;
}

// Our mixture against OpenCV's on the scene, frame by frame: masks and background images.
void expect_same_as_opencv(int channels, const std::function<double(int)> &rate, int history,
                           bool shadows)
{
  cv::Mat bg = make_background({96, 72});
  if (channels == 1)
    cv::cvtColor(bg, bg, cv::COLOR_BGR2GRAY);
  cv::RNG rng(3);
  Mog2Model ours(history, 16.0, shadows, 0.5);
  auto theirs = opencv_mog2(history, 16.0, shadows, 0.5);
  cv::Mat mo, mt, bo, bt;
  for (int i = 0; i < 160; ++i) {
    const cv::Mat frame = mixture_scene_frame(bg, i, rng);
    ours.apply(frame, mo, rate(i));
    theirs->apply(frame, mt, rate(i));
    ASSERT_EQ(cv::countNonZero(mo != mt), 0) << "mask, frame " << i;
    ours.background_image(bo);
    theirs->getBackgroundImage(bt);
    ASSERT_EQ(bo.type(), bt.type());
    ASSERT_EQ(cv::norm(bo, bt, cv::NORM_INF), 0) << "background, frame " << i;
  }
}

} // namespace

TEST(Mog2Model, EqualsOpenCvsMog2BitForBit)
{
  expect_same_as_opencv(
      3, [](int) { return -1.0; }, 500, true);
  expect_same_as_opencv(
      3, [](int) { return -1.0; }, 20, true); // reaches its history
  expect_same_as_opencv(
      3, [](int) { return 0.02; }, 500, true);
  expect_same_as_opencv(
      3, [](int i) { return i % 37 == 5 ? 1.0 : -1.0; }, 500, true);
  expect_same_as_opencv(
      3, [](int i) { return i % 3 == 0 ? 0.0 : -1.0; }, 500, false);
  expect_same_as_opencv(
      1, [](int) { return -1.0; }, 100, true);
}

// The held apply's one pass against OpenCV's two: learning-free on the frame, then learning on
// the frame with the background image pasted into the held rectangles.
TEST(Mog2Model, HeldApplyEqualsTwoOpenCvPasses)
{
  for (const double fixed : {-1.0, 0.01, 1.0}) {
    const cv::Mat bg = make_background({96, 72});
    cv::RNG rng(9);
    Mog2Model ours(500, 16.0, true, 0.5);
    auto theirs = opencv_mog2(500, 16.0, true, 0.5);
    cv::Mat mo, mt, held_mask, background, composite;
    long frames = 0;
    for (int i = 0; i < 150; ++i) {
      const cv::Mat frame = mixture_scene_frame(bg, i, rng);
      std::vector<cv::Rect> held;
      if (i >= 35)
        held.push_back({8 + (i - 35) / 2, 16, 26, 32}); // follows the first square
      if (i >= 55)
        held.push_back({56, 46, 24, 24}); // the one that stays
      if (i >= 60 && i < 80)
        held.push_back({-10, 60, 30, 30}); // cut by the border, overlapping nothing
      const double rate = fixed >= 0 ? fixed : 1.0 / std::min(2.0 * (frames + 1), 500.0);
      if (held.empty() || i == 0) {
        ours.apply(frame, mo, fixed);
        theirs->apply(frame, mt, fixed);
      } else {
        ours.background_image(background);
        ours.apply_held(frame, background, held, mo, rate);
        theirs->apply(frame, held_mask, 0.0);
        frame.copyTo(composite);
        const cv::Rect whole(0, 0, frame.cols, frame.rows);
        for (const cv::Rect &r : held)
          background(r & whole).copyTo(composite(r & whole));
        theirs->apply(composite, mt, rate);
        for (const cv::Rect &r : held)
          held_mask(r & whole).copyTo(mt(r & whole));
      }
      ++frames;
      ASSERT_EQ(cv::countNonZero(mo != mt), 0) << "rate " << fixed << ", frame " << i;
      cv::Mat bt;
      theirs->getBackgroundImage(bt);
      ours.background_image(background);
      ASSERT_EQ(cv::norm(background, bt, cv::NORM_INF), 0) << "rate " << fixed << ", frame " << i;
    }
  }
}

namespace
{

// A far person in dark clothes on a flat ground, as blur leaves them: 5 px wide, 24 px tall
// (rows 50-73), the ground's colour at 0.7 of its brightness, so that MOG2 takes every pixel
// of them for shadow and the flat ground leaves the texture test nothing to go by; and a cast
// shadow as dark, lying on the ground (30 x 3 px) away from them. Returns the last frame's
// blobs.
std::vector<Blob> dark_figure_blobs(const BackgroundParams &params,
                                    const std::vector<float> &heights, cv::Mat *mask_out = nullptr)
{
  BackgroundSubtractor sub(params);
  sub.set_person_heights(heights);
  return last_blobs(
      sub, cv::Mat(120, 160, CV_8UC3, cv::Scalar(140, 150, 160)),
      [](cv::Mat &frame, int i) {
        if (i < 30)
          return;
        const cv::Scalar dark(98, 105, 112);
        frame(cv::Rect(40 + 2 * (i - 30), 50, 5, 24)).setTo(dark);
        frame(cv::Rect(100 - 2 * (i - 30), 90, 30, 3)).setTo(dark);
      },
      mask_out);
}

} // namespace

TEST(BackgroundSubtractor, ShadowStandingUprightIsAPerson)
{
  const std::vector<float> small(120, 24.0f); // people 24 px tall everywhere
  BackgroundParams p;
  cv::Mat mask;
  // The figure, but for its bottom 0.15 × 24 px (4 rows: a cast shadow's blurred edge reaches
  // below the feet); the cast shadow lying on the ground, 3 px tall, stays shadow.
  std::vector<Blob> found = dark_figure_blobs(p, small, &mask);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].box, cv::Rect(58, 50, 5, 20));
  EXPECT_EQ(cv::countNonZero(mask(cv::Rect(0, 85, 160, 10))), 0);
  // Off, without heights, or where people are large (their texture is tested instead): the
  // figure is shadow, and nothing is found.
  BackgroundParams off = p;
  off.upright_shadow = 0;
  EXPECT_TRUE(dark_figure_blobs(off, small).empty());
  EXPECT_TRUE(dark_figure_blobs(p, {}).empty());
  EXPECT_TRUE(dark_figure_blobs(p, std::vector<float>(120, 40.0f)).empty());
  // A run must span upright_shadow of the height: 24 px is 0.6 of people 40 px tall, whose
  // rows the rule covers once upright_max_height does.
  BackgroundParams tall = p;
  tall.upright_max_height = 50;
  EXPECT_EQ(dark_figure_blobs(tall, std::vector<float>(120, 40.0f)).size(), 1u);
  tall.upright_shadow = 0.7;
  EXPECT_TRUE(dark_figure_blobs(tall, std::vector<float>(120, 40.0f)).empty());
  // Set without a restart, and checked.
  BackgroundSubtractor sub;
  sub.set_person_fit(true, 0.3);
  EXPECT_EQ(sub.params().upright_shadow, 0.3);
  EXPECT_THROW(sub.set_person_fit(true, 1.5), std::invalid_argument);
  BackgroundParams bad;
  bad.upright_trim = 1;
  EXPECT_THROW(BackgroundSubtractor{bad}, std::invalid_argument);
}
