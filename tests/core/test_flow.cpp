// SPDX-License-Identifier: LGPL-2.1-or-later
// Flow on images whose motion is known exactly.
#include "locomotion/flow.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <vector>

using namespace locomotion;

namespace
{

// A smooth random texture (blurred noise), so that sub-pixel shifts are well defined.
cv::Mat texture(cv::Size size, int seed)
{
  cv::Mat t(size, CV_8UC1);
  cv::theRNG().state = uint64(seed);
  cv::randu(t, 0, 256);
  cv::GaussianBlur(t, t, cv::Size(0, 0), 1.2);
  cv::normalize(t, t, 0, 255, cv::NORM_MINMAX);
  return t;
}

// A textured square over a flat background, its top-left at (x, y) (sub-pixel by warping).
cv::Mat scene(const cv::Mat &tex, cv::Size size, double x, double y)
{
  cv::Mat img(size, CV_8UC1, cv::Scalar(90));
  cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, x, 0, 1, y);
  cv::warpAffine(tex, img, m, size, cv::INTER_CUBIC, cv::BORDER_TRANSPARENT);
  return img;
}

// The whole image moved by (dx, dy), its new border reflected.
cv::Mat shifted(const cv::Mat &img, double dx, double dy)
{
  cv::Mat out;
  const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, dx, 0, 1, dy);
  cv::warpAffine(img, out, m, img.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
  return out;
}

struct Stats {
  double mean_dx = 0, mean_dy = 0, max_err = 0;
  int valid = 0;
};

Stats measure(const FlowField &f, const cv::Rect &inner, cv::Point2f truth)
{
  Stats st;
  for (int r = 0; r < f.rows; ++r)
    for (int c = 0; c < f.cols; ++c) {
      const cv::Point p(f.region.x + c * f.step, f.region.y + r * f.step);
      const size_t i = size_t(r) * f.cols + c;
      if (!inner.contains(p) || !f.valid[i])
        continue;
      const cv::Point2f v = f.vectors[i];
      st.mean_dx += v.x;
      st.mean_dy += v.y;
      st.max_err = std::max(st.max_err, double(cv::norm(v - truth)));
      ++st.valid;
    }
  if (st.valid) {
    st.mean_dx /= st.valid;
    st.mean_dy /= st.valid;
  }
  return st;
}

// The block matching this project had before its SIMD rewrite (whole-image absdiff and box filter
// per displacement into a cost volume), kept as the reference the fast one must equal exactly:
// same integer costs, same ties, same border rules. Returns the best displacement per sample and
// whether it passed the contrast and window-border tests (before the sub-pixel step).
struct ReferenceMatch {
  std::vector<cv::Point2f> vectors;
  std::vector<std::uint8_t> valid;
};

// The sub-pixel step as the estimator has it (one Lucas-Kanade step on the block).
cv::Point2f reference_refine(const cv::Mat &prev, const cv::Mat &cur, cv::Point p, cv::Point2f d,
                             int half)
{
  const int qx = p.x - int(d.x), qy = p.y - int(d.y);
  if (qx - half - 1 < 0 || qy - half - 1 < 0 || qx + half + 1 >= prev.cols ||
      qy + half + 1 >= prev.rows || p.x - half < 0 || p.y - half < 0 || p.x + half >= cur.cols ||
      p.y + half >= cur.rows)
    return {0, 0};
  double gxx = 0, gxy = 0, gyy = 0, bx = 0, by = 0;
  for (int y = -half; y <= half; ++y)
    for (int x = -half; x <= half; ++x) {
      const double gx = 0.5 * (prev.at<std::uint8_t>(qy + y, qx + x + 1) -
                               prev.at<std::uint8_t>(qy + y, qx + x - 1));
      const double gy = 0.5 * (prev.at<std::uint8_t>(qy + y + 1, qx + x) -
                               prev.at<std::uint8_t>(qy + y - 1, qx + x));
      const double e =
          double(cur.at<std::uint8_t>(p.y + y, p.x + x)) - prev.at<std::uint8_t>(qy + y, qx + x);
      gxx += gx * gx;
      gxy += gx * gy;
      gyy += gy * gy;
      bx += gx * e;
      by += gy * e;
    }
  const double det = gxx * gyy - gxy * gxy;
  if (det <= 1e-6 * (gxx + gyy) * (gxx + gyy) || det <= 0)
    return {0, 0};
  const double dx = -(gyy * bx - gxy * by) / det, dy = -(gxx * by - gxy * bx) / det;
  if (std::abs(dx) > 0.75 || std::abs(dy) > 0.75)
    return {0, 0};
  return {float(dx), float(dy)};
}

ReferenceMatch reference_block_matching(const cv::Mat &prev, const cv::Mat &cur,
                                        const cv::Rect &region_in, const FlowParams &params,
                                        const cv::Mat &mask)
{
  const int R = params.search_range, half = params.block_size / 2, s = params.step;
  const int D = 2 * R + 1, nd = D * D;
  const cv::Rect image(0, 0, cur.cols, cur.rows);
  const cv::Rect region = region_in & image;
  const int cols = (region.width + s - 1) / s, rows = (region.height + s - 1) / s;
  const size_t n = size_t(cols) * rows;
  ReferenceMatch out{std::vector<cv::Point2f>(n, cv::Point2f(0, 0)),
                     std::vector<std::uint8_t>(n, 0)};
  std::vector<std::uint8_t> wanted(n, 1);
  if (!mask.empty())
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c)
        wanted[size_t(r) * cols + c] =
            mask.at<std::uint8_t>(region.y + r * s, region.x + c * s) == 255;
  const cv::Rect work = cv::Rect(region.x - half, region.y - half, region.width + 2 * half,
                                 region.height + 2 * half) &
                        image;
  std::vector<float> volume(n * nd, std::numeric_limits<float>::max());
  const cv::Mat cur_w = cur(work);
  cv::Mat diff(work.size(), CV_8UC1), cost;
  for (int dy = -R; dy <= R; ++dy)
    for (int dx = -R; dx <= R; ++dx) {
      const cv::Rect src = cv::Rect(work.x - dx, work.y - dy, work.width, work.height);
      const cv::Rect inside = src & image;
      if (inside.area() == 0)
        continue;
      if (inside != src)
        diff.setTo(255);
      const cv::Rect in_work(inside.x - src.x, inside.y - src.y, inside.width, inside.height);
      cv::Mat d = diff(in_work);
      cv::absdiff(cur_w(in_work), prev(inside), d);
      cv::boxFilter(diff, cost, CV_16U, cv::Size(params.block_size, params.block_size),
                    cv::Point(-1, -1), false, cv::BORDER_REPLICATE);
      const int k = (dy + R) * D + (dx + R);
      for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c) {
          const size_t i = size_t(r) * cols + c;
          if (wanted[i])
            volume[i * nd + k] =
                cost.at<std::uint16_t>(region.y + r * s - work.y, region.x + c * s - work.x);
        }
    }
  const double block_px = double(params.block_size) * params.block_size;
  for (size_t i = 0; i < n; ++i) {
    if (!wanted[i])
      continue;
    const float *v = &volume[i * nd];
    int best = 0, counted = 0;
    double sum = 0;
    for (int k = 0; k < nd; ++k) {
      if (v[k] < v[best])
        best = k;
      if (v[k] != std::numeric_limits<float>::max()) {
        sum += v[k];
        ++counted;
      }
    }
    const int bx = best % D, by = best / D;
    if (bx == 0 || by == 0 || bx == D - 1 || by == D - 1 || counted == 0)
      continue;
    if ((sum / counted - v[best]) / block_px < params.min_contrast)
      continue;
    const int r = int(i) / cols, c = int(i) % cols;
    const cv::Point2f d(float(bx - R), float(by - R));
    out.vectors[i] = d + reference_refine(prev, cur, {region.x + c * s, region.y + r * s}, d, half);
    out.valid[i] = 1;
  }
  return out;
}

} // namespace

class FlowMethods : public ::testing::TestWithParam<FlowMethod>
{
};

TEST_P(FlowMethods, TexturedSquareMovingThreeRightTwoUp)
{
  const cv::Size size(160, 120);
  const cv::Mat tex = texture({40, 40}, 3);
  const cv::Mat prev = scene(tex, size, 50, 40), cur = scene(tex, size, 53, 38);
  FlowParams p;
  p.method = GetParam();
  FlowEstimator est(p);
  FlowField f;
  cv::Mat mask = cv::Mat::zeros(size, CV_8UC1);
  mask(cv::Rect(53, 38, 40, 40)).setTo(255);
  est.compute(prev, cur, cv::Rect(45, 30, 55, 55), f, mask);
  // Away from the square's edges, where blocks see only the square.
  const Stats st = measure(f, cv::Rect(58, 43, 30, 30), {3, -2});
  EXPECT_GT(st.valid, 150);
  EXPECT_NEAR(st.mean_dx, 3.0, 0.25);
  EXPECT_NEAR(st.mean_dy, -2.0, 0.25);
  // Block matching is exact on a pure translation; DIS smooths across the square's edges.
  EXPECT_LT(st.max_err, GetParam() == FlowMethod::BlockMatching ? 0.25 : 0.75);
  // Nothing measured off the mask.
  for (int r = 0; r < f.rows; ++r)
    for (int c = 0; c < f.cols; ++c)
      if (!mask.at<uchar>(f.region.y + r * f.step, f.region.x + c * f.step)) {
        EXPECT_FALSE(f.valid[size_t(r) * f.cols + c]);
      }
}

TEST_P(FlowMethods, SubPixelShift)
{
  const cv::Size size(160, 120);
  const cv::Mat tex = texture({40, 40}, 5);
  const cv::Mat prev = scene(tex, size, 50, 40), cur = scene(tex, size, 51.5, 40.5);
  FlowParams p;
  p.method = GetParam();
  FlowEstimator est(p);
  FlowField f;
  est.compute(prev, cur, cv::Rect(50, 40, 42, 42), f);
  const Stats st = measure(f, cv::Rect(58, 48, 26, 26), {1.5f, 0.5f});
  EXPECT_GT(st.valid, 100);
  EXPECT_NEAR(st.mean_dx, 1.5, 0.25);
  EXPECT_NEAR(st.mean_dy, 0.5, 0.25);
}

TEST_P(FlowMethods, StillFrameGivesZeroFlow)
{
  const cv::Size size(120, 90);
  const cv::Mat img = scene(texture({40, 40}, 9), size, 30, 20);
  FlowParams p;
  p.method = GetParam();
  FlowEstimator est(p);
  FlowField f;
  est.compute(img, img, cv::Rect(30, 20, 40, 40), f);
  const Stats st = measure(f, cv::Rect(30, 20, 40, 40), {0, 0});
  EXPECT_GT(st.valid, 300);
  EXPECT_LT(st.max_err, 0.1);
}

INSTANTIATE_TEST_SUITE_P(BothMethods, FlowMethods,
                         ::testing::Values(FlowMethod::BlockMatching, FlowMethod::Dis));

TEST(Flow, FlatRegionIsNotMeasured)
{
  const cv::Mat flat(80, 80, CV_8UC1, cv::Scalar(100));
  FlowEstimator est;
  FlowField f;
  est.compute(flat, flat, cv::Rect(10, 10, 40, 40), f);
  EXPECT_EQ(f.count_valid(), 0);
}

TEST(Flow, RegionIsClippedToTheImage)
{
  const cv::Size size(100, 80);
  const cv::Mat tex = texture({60, 60}, 11);
  const cv::Mat prev = scene(tex, size, 50, 30), cur = scene(tex, size, 52, 31);
  FlowEstimator est;
  FlowField f;
  est.compute(prev, cur, cv::Rect(60, 40, 100, 100), f);
  EXPECT_EQ(f.region, cv::Rect(60, 40, 40, 40));
  EXPECT_EQ(f.cols, 20);
  EXPECT_EQ(f.rows, 20);
  const Stats st = measure(f, cv::Rect(60, 40, 40, 40), {2, 1});
  EXPECT_GT(st.valid, 150);
  EXPECT_NEAR(st.mean_dx, 2.0, 0.25);
  EXPECT_NEAR(st.mean_dy, 1.0, 0.25);
  f = FlowField();
  est.compute(prev, cur, cv::Rect(200, 200, 10, 10), f);
  EXPECT_EQ(f.cols * f.rows, 0);
}

TEST(Flow, CoarseMaskIsSampledAtItsScale)
{
  const cv::Size size(160, 120);
  const cv::Mat tex = texture({40, 40}, 13);
  const cv::Mat prev = scene(tex, size, 50, 40), cur = scene(tex, size, 52, 40);
  cv::Mat half = cv::Mat::zeros(60, 80, CV_8UC1);
  half(cv::Rect(26, 20, 20, 20)).setTo(255); // frame pixels 52..92, 40..80
  FlowEstimator est;
  FlowField f;
  est.compute(prev, cur, cv::Rect(40, 30, 60, 60), f, half, 0.5);
  for (int r = 0; r < f.rows; ++r)
    for (int c = 0; c < f.cols; ++c) {
      const cv::Point p(f.region.x + c * f.step, f.region.y + r * f.step);
      if (f.valid[size_t(r) * f.cols + c]) {
        EXPECT_TRUE(cv::Rect(52, 40, 40, 40).contains(p));
      }
    }
  EXPECT_GT(f.count_valid(), 200);
}

namespace
{

// The scenes of the exactness and agreement tests: texture moving by (3.4, -2.2) px with a flat
// patch (ties and low contrast), a random mask, and regions inside the image and cut by each
// border.
struct ReferenceScene {
  cv::Mat prev, cur, mask;
  std::array<cv::Rect, 7> regions{{{30, 25, 40, 35},
                                   {-5, -4, 30, 30},
                                   {95, 70, 40, 40},
                                   {0, 60, 25, 30},
                                   {100, 0, 20, 20},
                                   {50, 40, 1, 1},
                                   {0, 0, 120, 90}}};
  ReferenceScene()
  {
    const cv::Size size(120, 90);
    prev = texture(size, 41);
    prev(cv::Rect(70, 10, 30, 25)).setTo(128);
    cur = shifted(prev, 3.4, -2.2);
    mask.create(size, CV_8UC1);
    cv::theRNG().state = 77;
    cv::randu(mask, 0, 2);
    mask *= 255;
  }
};

} // namespace

// The SIMD block matching equals the cost-volume reference exactly (the same samples measured,
// the same integer displacement under the sub-pixel step), on textured scenes moving by several
// pixels, for regions inside the image and cut by each border, with and without a mask, over
// block sizes, steps and search ranges; a flat patch gives ties.
TEST(Flow, BlockMatchingEqualsTheReferenceExactly)
{
  const ReferenceScene scene;
  const cv::Mat &prev = scene.prev, &cur = scene.cur, &mask = scene.mask;
  const auto &regions = scene.regions;
  int compared = 0, measured = 0;
  for (const int block : {3, 9})
    for (const int step : {1, 2, 3})
      for (const int range : {2, 12})
        for (const cv::Rect &region : regions)
          for (const bool masked : {false, true}) {
            FlowParams p;
            p.block_size = block;
            p.step = step;
            p.search_range = range;
            FlowEstimator est(p);
            FlowField f;
            const cv::Mat m = masked ? mask : cv::Mat();
            est.compute(prev, cur, region, f, m);
            const ReferenceMatch ref = reference_block_matching(prev, cur, region, p, m);
            ASSERT_EQ(f.valid.size(), ref.valid.size());
            for (size_t i = 0; i < f.valid.size(); ++i) {
              ASSERT_EQ(f.valid[i], ref.valid[i])
                  << "block " << block << " step " << step << " range " << range << " region "
                  << region << " masked " << masked << " sample " << i;
              if (!f.valid[i])
                continue;
              ASSERT_EQ(f.vectors[i], ref.vectors[i]) << "sample " << i;
              ++measured;
            }
            ++compared;
          }
  EXPECT_EQ(compared, 2 * 3 * 2 * 7 * 2);
  EXPECT_GT(measured, 10000);
}

TEST(Flow, RejectsBadParameters)
{
  FlowParams p;
  p.block_size = 4;
  EXPECT_THROW(FlowEstimator{p}, std::invalid_argument);
  p.block_size = 17;
  EXPECT_THROW(FlowEstimator{p}, std::invalid_argument);
  p = FlowParams();
  p.search_range = 0;
  EXPECT_THROW(FlowEstimator{p}, std::invalid_argument);
  FlowEstimator est;
  FlowField f;
  EXPECT_THROW(est.compute(cv::Mat(10, 10, CV_8UC3), cv::Mat(10, 10, CV_8UC3), {0, 0, 5, 5}, f),
               std::invalid_argument);
}

// Issue 16: on vtest.avi, `motionflow method=dis` crashed inside OpenCV's DIS after two
// consecutive regions of one size. The estimator handed DIS its previous output as the flow
// argument; DIS takes a flow of the images' size as an initial estimate and keeps that estimate
// for every later call, so a following region of another size read past it (a segmentation fault
// once the pyramid went one level deeper). The same sequence here: two 101 × 159 windows, then a
// 200 × 300 one (search range 12, block 7: 31 px of context around each box).
TEST(FlowDis, SameSizeTwiceThenALargerRegion)
{
  const cv::Size size(640, 480);
  const cv::Mat tex = texture(size, 21);
  const cv::Mat cur = shifted(tex, 2, 1);
  FlowParams p;
  p.method = FlowMethod::Dis;
  p.search_range = 12;
  FlowEstimator est(p);
  const cv::Rect regions[] = {
      {200, 150, 39, 97}, {200, 150, 39, 97}, {150, 100, 138, 238}, {300, 200, 39, 97}};
  for (const cv::Rect &region : regions) {
    FlowField f;
    est.compute(tex, cur, region, f);
    EXPECT_EQ(f.method, FlowMethod::Dis);
    const Stats st = measure(f, region, {2, 1});
    EXPECT_EQ(st.valid, f.cols * f.rows);
    EXPECT_NEAR(st.mean_dx, 2.0, 0.2) << region;
    EXPECT_NEAR(st.mean_dy, 1.0, 0.2) << region;
  }
}

// The sizes DIS takes with the estimator's settings (patch 8, finest level 0), checked against
// OpenCV itself: it refuses smaller images or switches the instance to other settings for good.
TEST(FlowDis, TakesTheSizesOpenCvKeepsItsSettingsFor)
{
  FlowParams p;
  p.method = FlowMethod::Dis;
  const FlowEstimator est(p);
  const cv::Size fits[] = {{8, 12}, {12, 8}, {8, 200}, {200, 8}, {100, 100}};
  const cv::Size too_small[] = {{7, 100}, {100, 7}, {11, 11}, {8, 11}, {11, 8}};
  const auto opencv_keeps = [](cv::Size s) {
    const cv::Ptr<cv::DISOpticalFlow> dis =
        cv::DISOpticalFlow::create(cv::DISOpticalFlow::PRESET_FAST);
    dis->setFinestScale(0);
    cv::Mat flow;
    try {
      dis->calc(texture(s, 1), texture(s, 2), flow);
    } catch (const cv::Exception &) {
      return false;
    }
    return dis->getFinestScale() == 0 && dis->getPatchSize() == 8 && flow.size() == s;
  };
  for (const cv::Size s : fits) {
    EXPECT_TRUE(est.dis_fits(s)) << s;
    EXPECT_TRUE(opencv_keeps(s)) << s;
  }
  for (const cv::Size s : too_small) {
    EXPECT_FALSE(est.dis_fits(s)) << s;
    EXPECT_FALSE(opencv_keeps(s)) << s;
  }
}

// Boxes of 1 to 64 px (square for every size; thin and flat ones for some), in the middle and
// touching or hanging over every border and corner of the frame, in the order a stream would give
// them to one estimator. A frame of 160 × 120 px always leaves room for the context DIS needs;
// one of 64 × 7 px never does (thinner than a patch), and block matching (with small blocks)
// measures there instead. The whole frame moves by (2, 1).
TEST(FlowDis, BoxSizesAndPositionsAtEveryBorder)
{
  for (const cv::Size size : {cv::Size(160, 120), cv::Size(64, 7)}) {
    const cv::Mat prev = texture(size, 31);
    const cv::Mat cur = shifted(prev, 2, 1);
    const bool room = size.height >= 8;
    FlowParams p;
    p.method = FlowMethod::Dis;
    p.search_range = room ? 12 : 3;
    p.block_size = room ? 7 : 3;
    FlowEstimator est(p);
    std::vector<cv::Size> boxes;
    for (int n = 1; n <= 64; ++n)
      boxes.emplace_back(n, n);
    for (const int n : {1, 2, 3, 5, 8, 13, 21, 34, 55, 64})
      for (const cv::Size b : {cv::Size(n, 1), cv::Size(1, n), cv::Size(n, 64), cv::Size(64, n)})
        boxes.push_back(b);
    double err_sum = 0;
    int err_n = 0;
    for (const cv::Size box : boxes)
      // Left, centre, right (flush, then hanging half over) by top, middle, bottom.
      for (const int ax : {0, 1, 2, 3, 4})
        for (const int ay : {0, 1, 2, 3, 4}) {
          const int xs[] = {0, (size.width - box.width) / 2, size.width - box.width, -box.width / 2,
                            size.width - (box.width + 1) / 2};
          const int ys[] = {0, (size.height - box.height) / 2, size.height - box.height,
                            -box.height / 2, size.height - (box.height + 1) / 2};
          const cv::Rect region(cv::Point(xs[ax], ys[ay]), box);
          FlowField f;
          est.compute(prev, cur, region, f);
          const cv::Rect inside = region & cv::Rect(cv::Point(), size);
          ASSERT_EQ(f.region, inside) << region;
          ASSERT_EQ(f.method, room ? FlowMethod::Dis : FlowMethod::BlockMatching) << region;
          for (int r = 0; r < f.rows; ++r)
            for (int c = 0; c < f.cols; ++c) {
              const size_t i = size_t(r) * f.cols + c;
              if (!f.valid[i])
                continue;
              const cv::Point2f v = f.vectors[i];
              ASSERT_TRUE(std::isfinite(v.x) && std::isfinite(v.y)) << region;
              ASSERT_LT(cv::norm(v), 2.0 * p.search_range) << region;
              // Where the motion is defined (the sample came from inside the frame).
              const cv::Point q(f.region.x + c * f.step, f.region.y + r * f.step);
              if (cv::Rect(4, 3, size.width - 8, size.height - 6).contains(q)) {
                err_sum += cv::norm(v - cv::Point2f(2, 1));
                ++err_n;
              }
            }
        }
    // Boxes are measured, and right on average.
    ASSERT_GT(err_n, room ? 20000 : 500) << size;
    EXPECT_LT(err_sum / err_n, 0.1) << size;
  }
}

TEST(LegsRegion, KeepsTheBoxsGridFromAboveTheHipsDown)
{
  const cv::Rect box(100, 50, 30, 101); // head at 50, feet at 150
  const cv::Rect legs = legs_region(box, 150.0, 50.0, 2, 0.6, 4);
  // 150 - 60 - 4 = 86: the first grid row at or above it is 50 + 18 * 2 = 86.
  EXPECT_EQ(legs, cv::Rect(100, 86, 30, 65));
  const cv::Rect odd = legs_region(box, 150.0, 50.0, 3, 0.6, 4);
  EXPECT_EQ((odd.y - box.y) % 3, 0);
  EXPECT_LE(odd.y, 86);
  EXPECT_EQ(odd.y + odd.height, box.y + box.height);
}

TEST(LegsRegion, IsTheWholeBoxWithoutFeetAndHead)
{
  const cv::Rect box(10, 20, 30, 40);
  EXPECT_EQ(legs_region(box, NAN, 20.0, 2), box);
  EXPECT_EQ(legs_region(box, 60.0, NAN, 2), box);
  EXPECT_EQ(legs_region(box, 20.0, 60.0, 2), box);         // feet above the head
  EXPECT_EQ(legs_region(box, 60.0, 20.0, 2, 1.0, 0), box); // the fraction takes it all
  EXPECT_EQ(legs_region(cv::Rect(), 60.0, 20.0, 2), cv::Rect());
}

// The coarse to fine search on whole-image translations of a fine texture (blurred noise, which
// half resolution keeps little of): small, sub-pixel, and far from zero motion (near the window's
// edge, far from the no-motion start), for block sizes and steps. Most samples get the true
// motion (at least 94.7 % measured); the others are local minima of the costs, which the
// exhaustive search does not stop at.
TEST(FlowCoarseToFine, FindsKnownShiftsAcrossTheWindow)
{
  const cv::Size size(160, 120);
  const cv::Mat base = texture(size, 23);
  const cv::Point2f shifts[] = {{0, 0}, {3, -2}, {1.5f, 0.5f}, {11, -9}, {-10.5f, 7}, {-6, 11}};
  double worst = 1;
  for (const cv::Point2f shift : shifts)
    for (const int block : {5, 7, 9})
      for (const int step : {1, 2, 3}) {
        const cv::Mat cur = shifted(base, shift.x, shift.y);
        FlowParams p;
        p.search = FlowSearch::CoarseToFine;
        p.search_range = 12;
        p.block_size = block;
        p.step = step;
        FlowEstimator est(p);
        FlowField f;
        const cv::Rect region(50, 35, 60, 50);
        est.compute(base, cur, region, f);
        int right = 0;
        for (size_t i = 0; i < f.valid.size(); ++i)
          right += f.valid[i] && cv::norm(f.vectors[i] - shift) < 0.3;
        const int samples = f.cols * f.rows;
        EXPECT_GT(right, samples * 93 / 100)
            << "shift " << shift << " block " << block << " step " << step;
        worst = std::min(worst, double(right) / samples);
      }
  std::printf("coarse to fine: at least %.1f %% of the samples right\n", 100 * worst);
}

// Two motions in one region, one of them far from the other: a textured square moving 10 px
// left and 8 px down over a textured background moving 2 px right. Each sample's start comes
// from its own coarse match, so both are found; blocks that straddle the square's edge are not
// scored.
TEST(FlowCoarseToFine, TwoMotionsFarApartInOneRegion)
{
  const cv::Size size(180, 140);
  const cv::Mat back = texture(size, 31), square = texture({50, 50}, 37);
  const auto frame = [&](double bx, double sx, double sy) {
    cv::Mat img = shifted(back, bx, 0);
    cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, sx, 0, 1, sy);
    cv::warpAffine(square, img, m, size, cv::INTER_CUBIC, cv::BORDER_TRANSPARENT);
    return img;
  };
  const cv::Mat prev = frame(0, 80, 40), cur = frame(2, 70, 48);
  FlowParams p;
  p.search = FlowSearch::CoarseToFine;
  p.search_range = 12;
  FlowEstimator est(p);
  FlowField f;
  est.compute(prev, cur, cv::Rect(40, 30, 110, 90), f);
  const Stats in_square = measure(f, cv::Rect(76, 54, 38, 38), {-10, 8});
  EXPECT_GT(in_square.valid, 300);
  EXPECT_LT(in_square.max_err, 0.3);
  // The background left of and below the square, away from its edges.
  const Stats left = measure(f, cv::Rect(44, 34, 16, 80), {2, 0});
  EXPECT_GT(left.valid, 250);
  EXPECT_LT(left.max_err, 0.3);
}

// A textureless patch inside a textured, moving image stays unmeasured where every displacement
// of the window sees only the patch: the contrast test (mean over the lattice) rejects its blocks
// as the exhaustive search's (mean over the window) does; the textured rest is measured.
TEST(FlowCoarseToFine, TexturelessBlocksStayInvalid)
{
  const cv::Size size(160, 130);
  cv::Mat base = texture(size, 43);
  const cv::Rect flat(40, 25, 64, 64);
  base(flat).setTo(120);
  const cv::Mat cur = shifted(base, 4, -3);
  // Samples whose block (7 px) is flat in both frames at every displacement within 12 px.
  const cv::Rect inner(flat.x + 15, flat.y + 15, flat.width - 30, flat.height - 30);
  for (const FlowSearch search : {FlowSearch::Exhaustive, FlowSearch::CoarseToFine}) {
    FlowParams p;
    p.search = search;
    p.search_range = 12;
    FlowEstimator est(p);
    FlowField f;
    est.compute(base, cur, cv::Rect(14, 14, 132, 102), f);
    int flat_samples = 0, textured = 0, textured_valid = 0;
    for (int r = 0; r < f.rows; ++r)
      for (int c = 0; c < f.cols; ++c) {
        const cv::Point q(f.region.x + c * f.step, f.region.y + r * f.step);
        const bool valid = f.valid[size_t(r) * f.cols + c];
        if (inner.contains(q)) {
          EXPECT_FALSE(valid) << "sample at " << q;
          ++flat_samples;
        } else if (!cv::Rect(flat.x - 8, flat.y - 8, flat.width + 16, flat.height + 16)
                        .contains(q)) {
          ++textured;
          textured_valid += valid;
        }
      }
    EXPECT_GT(flat_samples, 250);
    EXPECT_GT(textured_valid, textured * 9 / 10);
    // And a flat image gives nothing at all.
    const cv::Mat grey(80, 80, CV_8UC1, cv::Scalar(100));
    est.compute(grey, grey, cv::Rect(10, 10, 40, 40), f);
    EXPECT_EQ(f.count_valid(), 0);
  }
}

// On the reference test's scenes (regions inside the image and cut by each border, with and
// without a mask, over block sizes, steps and search ranges; a flat patch) coarse to fine gives
// the exhaustive search's match and validity on most samples, and a vector far from the
// exhaustive one on few of those both measured.
TEST(FlowCoarseToFine, AgreesWithTheExhaustiveSearch)
{
  const ReferenceScene scene;
  const cv::Mat &prev = scene.prev, &cur = scene.cur, &mask = scene.mask;
  const auto &regions = scene.regions;
  int samples = 0, same = 0, both = 0, far = 0;
  for (const int block : {3, 7, 9})
    for (const int step : {1, 2, 3})
      for (const int range : {2, 7, 12})
        for (const cv::Rect &region : regions)
          for (const bool masked : {false, true}) {
            FlowParams p;
            p.block_size = block;
            p.step = step;
            p.search_range = range;
            FlowEstimator exhaustive(p);
            p.search = FlowSearch::CoarseToFine;
            FlowEstimator c2f(p);
            FlowField fe, fc;
            const cv::Mat m = masked ? mask : cv::Mat();
            exhaustive.compute(prev, cur, region, fe, m);
            c2f.compute(prev, cur, region, fc, m);
            ASSERT_EQ(fe.valid.size(), fc.valid.size());
            for (size_t i = 0; i < fe.valid.size(); ++i) {
              if (masked && !mask.at<std::uint8_t>(fe.region.y + int(i) / fe.cols * fe.step,
                                                   fe.region.x + int(i) % fe.cols * fe.step))
                continue;
              ++samples;
              same +=
                  fe.valid[i] == fc.valid[i] && (!fe.valid[i] || fe.vectors[i] == fc.vectors[i]);
              if (fe.valid[i] && fc.valid[i]) {
                ++both;
                far += cv::norm(fe.vectors[i] - fc.vectors[i]) > 1.5;
              }
            }
          }
  EXPECT_GT(both, 10000);
  // Measured: 94.9 % the same, 5.9 % more than 1.5 px apart (local minima of the fine texture).
  EXPECT_GT(double(same) / samples, 0.93) << same << " of " << samples;
  EXPECT_LT(double(far) / both, 0.08) << far << " of " << both;
}
