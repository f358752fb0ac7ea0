// Flow on images whose motion is known exactly.
#include "locomotion/flow.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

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
