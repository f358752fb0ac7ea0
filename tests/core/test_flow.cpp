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
