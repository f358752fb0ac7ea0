#include "locomotion/flow.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace locomotion
{

int FlowField::count_valid() const
{
  return int(std::count_if(valid.begin(), valid.end(), [](std::uint8_t v) { return v != 0; }));
}

FlowEstimator::FlowEstimator(const FlowParams &params) : params_(params)
{
  // Costs are summed in 16 bits: 15 × 15 × 255 still fits.
  if (params_.block_size < 3 || params_.block_size > 15 || params_.block_size % 2 == 0)
    throw std::invalid_argument("flow block size must be odd, from 3 to 15");
  if (params_.search_range < 1 || params_.search_range > 64)
    throw std::invalid_argument("flow search range must be 1 to 64 pixels");
  if (params_.step < 1)
    throw std::invalid_argument("flow grid step must be at least 1 pixel");
  if (params_.method == FlowMethod::Dis) {
    // The fast preset, but down to full resolution: it is tuned for whole frames (its finest
    // level is a quarter of the image), and a person's box is small.
    dis_ = cv::DISOpticalFlow::create(cv::DISOpticalFlow::PRESET_FAST);
    dis_->setFinestScale(0);
    dis_short_ = dis_->getPatchSize() << dis_->getFinestScale();
    for (dis_long_ = dis_short_; !dis_fits({dis_long_, dis_long_});)
      ++dis_long_;
  }
}

void FlowEstimator::compute(const cv::Mat &prev, const cv::Mat &cur, const cv::Rect &region,
                            FlowField &out, const cv::Mat &mask, double mask_scale)
{
  if (prev.type() != CV_8UC1 || cur.type() != CV_8UC1 || prev.size() != cur.size())
    throw std::invalid_argument("flow needs two 8-bit gray images of one size");
  const int s = params_.step;
  out.region = region & cv::Rect(0, 0, cur.cols, cur.rows);
  out.step = s;
  out.cols = out.region.width > 0 ? (out.region.width + s - 1) / s : 0;
  out.rows = out.region.height > 0 ? (out.region.height + s - 1) / s : 0;
  const size_t n = size_t(out.cols) * out.rows;
  out.vectors.assign(n, cv::Point2f(0, 0));
  out.valid.assign(n, 0);
  out.method = params_.method;
  if (n == 0)
    return;

  // Which samples to measure: the foreground ones (all when no mask is given).
  wanted_.assign(n, 1);
  if (!mask.empty()) {
    for (int r = 0; r < out.rows; ++r) {
      const int my = std::min(mask.rows - 1, int((out.region.y + r * s) * mask_scale));
      const std::uint8_t *mp = mask.ptr<std::uint8_t>(my);
      for (int c = 0; c < out.cols; ++c) {
        const int mx = std::min(mask.cols - 1, int((out.region.x + c * s) * mask_scale));
        wanted_[size_t(r) * out.cols + c] = mp[mx] == 255;
      }
    }
  }
  if (params_.method == FlowMethod::Dis)
    dis(prev, cur, out);
  else
    block_matching(prev, cur, out);
}

// Exhaustive block matching written with whole-image OpenCV operations: for each displacement, one
// absdiff and one box filter over the region give every block's SAD at once (vectorised), and
// only the grid samples are kept in a cost volume. OpenCV has no sparse block matcher for
// arbitrary points, hence this.
void FlowEstimator::block_matching(const cv::Mat &prev, const cv::Mat &cur, FlowField &out)
{
  const int R = params_.search_range, half = params_.block_size / 2, s = out.step;
  const int D = 2 * R + 1, nd = D * D;
  const cv::Rect image(0, 0, cur.cols, cur.rows);
  // Pixels the blocks of the region's samples cover.
  const cv::Rect work = cv::Rect(out.region.x - half, out.region.y - half,
                                 out.region.width + 2 * half, out.region.height + 2 * half) &
                        image;
  const size_t n = out.valid.size();
  volume_.assign(n * nd, std::numeric_limits<float>::max());
  const cv::Mat cur_w = cur(work);
  diff_.create(work.size(), CV_8UC1);

  for (int dy = -R; dy <= R; ++dy)
    for (int dx = -R; dx <= R; ++dx) {
      // Current pixel p matches previous pixel p - d.
      const cv::Rect src = cv::Rect(work.x - dx, work.y - dy, work.width, work.height);
      const cv::Rect inside = src & image;
      if (inside.area() == 0)
        continue;
      // Outside the previous image nothing matches: the worst cost.
      if (inside != src)
        diff_.setTo(255);
      const cv::Rect in_work(inside.x - src.x, inside.y - src.y, inside.width, inside.height);
      cv::Mat d = diff_(in_work);
      cv::absdiff(cur_w(in_work), prev(inside), d);
      cv::boxFilter(diff_, cost_, CV_16U, cv::Size(params_.block_size, params_.block_size),
                    cv::Point(-1, -1), false, cv::BORDER_REPLICATE);
      const int k = (dy + R) * D + (dx + R);
      for (int r = 0; r < out.rows; ++r) {
        const int y = out.region.y + r * s - work.y;
        const std::uint16_t *cp = cost_.ptr<std::uint16_t>(y);
        for (int c = 0; c < out.cols; ++c) {
          const size_t i = size_t(r) * out.cols + c;
          if (wanted_[i])
            volume_[i * nd + k] = cp[out.region.x + c * s - work.x];
        }
      }
    }

  const double block_px = double(params_.block_size) * params_.block_size;
  for (size_t i = 0; i < n; ++i) {
    if (!wanted_[i])
      continue;
    const float *v = &volume_[i * nd];
    int best = 0;
    double sum = 0;
    int counted = 0;
    for (int k = 0; k < nd; ++k) {
      if (v[k] < v[best])
        best = k;
      if (v[k] != std::numeric_limits<float>::max()) {
        sum += v[k];
        ++counted;
      }
    }
    const int bx = best % D, by = best / D;
    // A best match on the border of the window may lie beyond it.
    if (bx == 0 || by == 0 || bx == D - 1 || by == D - 1 || counted == 0)
      continue;
    if ((sum / counted - v[best]) / block_px < params_.min_contrast)
      continue;
    const int r = int(i) / out.cols, c = int(i) % out.cols;
    const cv::Point p(out.region.x + c * s, out.region.y + r * s);
    const cv::Point2f d(float(bx - R), float(by - R));
    out.vectors[i] = d + refine(prev, cur, p, d, half);
    out.valid[i] = 1;
  }
}

// Sub-pixel refinement of an integer match: one Gauss-Newton (Lucas-Kanade) step on the block.
// Exact for a zero residual, unlike a parabola through SAD costs, which is biased by the texture's
// asymmetry. Keeps the integer match where the step is ill-conditioned or leaves the pixel.
cv::Point2f FlowEstimator::refine(const cv::Mat &prev, const cv::Mat &cur, cv::Point p,
                                  cv::Point2f d, int half)
{
  const int qx = p.x - int(d.x), qy = p.y - int(d.y);
  if (qx - half - 1 < 0 || qy - half - 1 < 0 || qx + half + 1 >= prev.cols ||
      qy + half + 1 >= prev.rows || p.x - half < 0 || p.y - half < 0 || p.x + half >= cur.cols ||
      p.y + half >= cur.rows)
    return {0, 0};
  double gxx = 0, gxy = 0, gyy = 0, bx = 0, by = 0;
  for (int y = -half; y <= half; ++y) {
    const std::uint8_t *pp = prev.ptr<std::uint8_t>(qy + y);
    const std::uint8_t *pu = prev.ptr<std::uint8_t>(qy + y - 1);
    const std::uint8_t *pd = prev.ptr<std::uint8_t>(qy + y + 1);
    const std::uint8_t *cp = cur.ptr<std::uint8_t>(p.y + y);
    for (int x = -half; x <= half; ++x) {
      const double gx = 0.5 * (pp[qx + x + 1] - pp[qx + x - 1]);
      const double gy = 0.5 * (pd[qx + x] - pu[qx + x]);
      const double e = double(cp[p.x + x]) - pp[qx + x];
      gxx += gx * gx;
      gxy += gx * gy;
      gyy += gy * gy;
      bx += gx * e;
      by += gy * e;
    }
  }
  const double det = gxx * gyy - gxy * gxy;
  if (det <= 1e-6 * (gxx + gyy) * (gxx + gyy) || det <= 0)
    return {0, 0};
  // cur(x) = prev(x - d - delta) ~ prev(x - d) - grad . delta
  const double dx = -(gyy * bx - gxy * by) / det, dy = -(gxx * by - gxy * bx) / det;
  if (std::abs(dx) > 0.75 || std::abs(dy) > 0.75)
    return {0, 0};
  return {float(dx), float(dy)};
}

bool FlowEstimator::dis_fits(cv::Size size) const
{
  if (!dis_)
    return false;
  const int patch = dis_->getPatchSize(), finest = dis_->getFinestScale();
  const int shorter = std::min(size.width, size.height), longer = std::max(size.width, size.height);
  if (shorter < (patch << finest))
    return false;
  // OpenCV's choice of the coarsest level (modules/video/src/dis_flow.cpp, 4.x): motion up to a
  // quarter of the longer side, and no level whose shorter side is under a patch.
  const int by_motion = int(std::log(longer / (4.0 * patch)) / std::log(2.0) + 0.5);
  const int by_patch = int(std::log(double(shorter / patch)) / std::log(2.0));
  return std::min(by_motion, by_patch) >= finest;
}

namespace
{

// A continuous image of this size and type over storage, which grows only when too small.
cv::Mat scratch(cv::Mat &storage, cv::Size size, int type)
{
  const size_t bytes = size_t(size.area()) * CV_ELEM_SIZE(type);
  if (storage.total() < bytes)
    storage.create(1, int(bytes), CV_8UC1);
  return cv::Mat(size, type, storage.data);
}

// r grown to at least size around its centre, as far as the image allows, then moved inside it
// (it still covers r when r lies in the image).
cv::Rect grow_within(const cv::Rect &r, cv::Size size, cv::Size image)
{
  const int w = std::min(std::max(r.width, size.width), image.width);
  const int h = std::min(std::max(r.height, size.height), image.height);
  const int x = std::clamp(r.x - (w - r.width) / 2, 0, image.width - w);
  const int y = std::clamp(r.y - (h - r.height) / 2, 0, image.height - h);
  return {x, y, w, h};
}

} // namespace

void FlowEstimator::dis(const cv::Mat &prev, const cv::Mat &cur, FlowField &out)
{
  // DIS needs context around the region to go coarse to fine; flow is measured backwards (from
  // the current image to the previous one) and negated, to match block matching's convention.
  const int margin = 2 * params_.search_range + params_.block_size;
  const cv::Rect image(0, 0, cur.cols, cur.rows);
  cv::Rect work = cv::Rect(out.region.x - margin, out.region.y - margin,
                           out.region.width + 2 * margin, out.region.height + 2 * margin) &
                  image;
  // Small regions, or regions cut by the frame's border, get more context up to the size DIS
  // takes; where the frame itself is smaller, block matching measures the region.
  cv::Size want(std::max(work.width, dis_short_), std::max(work.height, dis_short_));
  if (!dis_fits(want)) {
    if ((want.height >= want.width && cur.rows >= dis_long_) || cur.cols < dis_long_)
      want.height = dis_long_;
    else
      want.width = dis_long_;
  }
  work = grow_within(work, want, image.size());
  if (!dis_fits(work.size())) {
    block_matching(prev, cur, out);
    out.method = FlowMethod::BlockMatching;
    return;
  }

  // Continuous copies, as DIS requires.
  const cv::Mat c = scratch(dis_cur_buf_, work.size(), CV_8UC1);
  const cv::Mat p = scratch(dis_prev_buf_, work.size(), CV_8UC1);
  cur(work).copyTo(c);
  prev(work).copyTo(p);
  // The flow argument is an input too: DIS takes a CV_32FC2 flow of the images' size as its
  // initial estimate and keeps that estimate's pyramid for every later call, whatever their size
  // (OpenCV 4.6 then reads past its buffers and crashes). So it gets one on every call, zero:
  // the previous call's output would be another region's flow.
  cv::Mat flow = scratch(dis_flow_buf_, work.size(), CV_32FC2);
  flow.setTo(cv::Scalar::all(0));
  dis_->calc(c, p, flow);
  const int s = out.step;
  for (int r = 0; r < out.rows; ++r)
    for (int col = 0; col < out.cols; ++col) {
      const size_t i = size_t(r) * out.cols + col;
      if (!wanted_[i])
        continue;
      const cv::Point2f f =
          flow.at<cv::Point2f>(out.region.y + r * s - work.y, out.region.x + col * s - work.x);
      if (!std::isfinite(f.x) || !std::isfinite(f.y))
        continue;
      out.vectors[i] = -f;
      out.valid[i] = 1;
    }
}

} // namespace locomotion
