// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/flow.hpp"

#include <opencv2/core/hal/intrin.hpp>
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

cv::Rect legs_region(const cv::Rect &box, double foot_y, double head_y, int step,
                     double legs_fraction, int margin_px)
{
  if (!std::isfinite(foot_y) || !std::isfinite(head_y) || !(foot_y > head_y) || step < 1 ||
      box.height <= 0)
    return box;
  const double top = foot_y - legs_fraction * (foot_y - head_y) - margin_px;
  if (!(top > box.y))
    return box;
  const int skip = std::min(int((top - box.y) / step), (box.height - 1) / step);
  return {box.x, box.y + skip * step, box.width, box.height - skip * step};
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

// Exhaustive block matching over the foreground samples only. For each displacement d, the
// absolute differences |cur(q) - prev(q - d)| are taken once over the pixels the wanted samples'
// blocks cover (255 where q - d leaves the image; block pixels beyond the image's border repeat
// the nearest pixel's difference), summed down the block's rows in 16 bits, then across its
// columns, and read at the wanted samples, which keep a running best cost, its displacement and
// the sum of all costs: no cost volume is stored. SIMD where OpenCV has it (universal intrinsics);
// the costs are exact integers, so the result does not depend on the order of the sums.
void FlowEstimator::block_matching(const cv::Mat &prev, const cv::Mat &cur, FlowField &out)
{
  const int R = params_.search_range, half = params_.block_size / 2, s = out.step;
  const int B = params_.block_size, D = 2 * R + 1;
  const int W = cur.cols, H = cur.rows;
  const cv::Rect image(0, 0, W, H);
  // Pixels the blocks of the region's samples cover: a displacement that moves all of them out
  // of the previous image matches nothing there and is not searched.
  const cv::Rect work = cv::Rect(out.region.x - half, out.region.y - half,
                                 out.region.width + 2 * half, out.region.height + 2 * half) &
                        image;
  // The wanted samples in grid-row order, and the span of grid columns they take.
  int c_lo = out.cols, c_hi = -1;
  samples_.clear();
  sample_rows_.clear();
  for (int r = 0; r < out.rows; ++r) {
    const int first = int(samples_.size());
    for (int c = 0; c < out.cols; ++c)
      if (wanted_[size_t(r) * out.cols + c]) {
        samples_.push_back({r * out.cols + c, c});
        c_lo = std::min(c_lo, c);
        c_hi = std::max(c_hi, c);
      }
    if (int(samples_.size()) > first)
      sample_rows_.push_back({r, first, int(samples_.size())});
  }
  if (samples_.empty())
    return;
  const int r_lo = sample_rows_.front().row, r_hi = sample_rows_.back().row;
  // The blocks of those samples, in unclamped pixel coordinates: (ox, oy) is the top-left; each
  // row of differences is padded to whole SIMD vectors (the padding's sums are never read).
  const int ox = out.region.x + c_lo * s - half, oy = out.region.y + r_lo * s - half;
  const int pw = (c_hi - c_lo) * s + B, ph = (r_hi - r_lo) * s + B;
  const int stride = (pw + 15) / 16 * 16;
  diff_.resize(size_t(stride) * ph);
  colsum_.assign(size_t(stride) + 16, 0);
  rowsum_.resize(size_t(stride) + 16);
  for (Sample &q : samples_)
    q.offset = (q.offset - c_lo) * s; // now the block's left column in rowsum_
  const size_t m = samples_.size();
  // Costs are at most 15 x 15 x 255 < 65535, so the first one searched always replaces this.
  best_cost_.assign(m, std::numeric_limits<std::uint16_t>::max());
  best_k_.assign(m, 0);
  cost_sum_.assign(m, 0);
  int counted = 0; // displacements searched (the same for every sample)

  // Padded column u lies at x = clamp(ox + u); the part of the padding inside the image is
  // [u_in0, u_in1).
  const int u_in0 = std::max(0, -ox), u_in1 = std::min(pw, W - ox);
  for (int dy = -R; dy <= R; ++dy)
    for (int dx = -R; dx <= R; ++dx) {
      const cv::Rect src = cv::Rect(work.x - dx, work.y - dy, work.width, work.height);
      if ((src & image).area() == 0)
        continue;
      const int k = (dy + R) * D + (dx + R);
      ++counted;
      // Differences of the padded block area.
      for (int v = 0; v < ph; ++v) {
        const int y = std::clamp(oy + v, 0, H - 1), py = y - dy;
        std::uint8_t *a = &diff_[size_t(v) * stride];
        if (py < 0 || py >= H) {
          std::fill(a, a + pw, std::uint8_t(255));
          continue;
        }
        const std::uint8_t *cp = cur.ptr<std::uint8_t>(y), *pp = prev.ptr<std::uint8_t>(py);
        // Columns whose previous pixel (x - dx) lies in the image, within the inside part.
        const int m0 = std::max(u_in0, dx - ox), m1 = std::min(u_in1, W + dx - ox);
        int u = u_in0;
        for (; u < std::min(m0, u_in1); ++u)
          a[u] = 255;
        if (m0 < m1) {
          const std::uint8_t *c0 = cp + ox, *p0 = pp + ox - dx;
#if CV_SIMD128
          if (m1 - u >= 16) {
            for (; u + 16 <= m1; u += 16)
              cv::v_store(a + u, cv::v_absdiff(cv::v_load(c0 + u), cv::v_load(p0 + u)));
            // The last whole vector ends at m1 (it overlaps the one before).
            if (u < m1) {
              u = m1 - 16;
              cv::v_store(a + u, cv::v_absdiff(cv::v_load(c0 + u), cv::v_load(p0 + u)));
              u = m1;
            }
          }
#endif
          for (; u < m1; ++u)
            a[u] = std::uint8_t(std::abs(int(c0[u]) - int(p0[u])));
        }
        for (; u < u_in1; ++u)
          a[u] = 255;
        // Beyond the image's border: the nearest column's difference.
        for (int w = 0; w < u_in0; ++w)
          a[w] = a[u_in0];
        for (int w = u_in1; w < pw; ++w)
          a[w] = a[u_in1 - 1];
      }
      // Block sums at the wanted samples, grid row by grid row. The column sums over the block's
      // rows slide down from one grid row to the next where that adds and removes fewer rows
      // than summing afresh (exact: the sums stay within 16 bits).
      std::uint16_t *cs = colsum_.data(), *rs = rowsum_.data();
      int top = -B; // the first row of the block colsum_ holds
      for (const SampleRow &row : sample_rows_) {
        const int v0 = (row.row - r_lo) * s;
        const int move = v0 - top;
        if (move < B && 2 * move < B) {
          for (int j = 0; j < move; ++j) {
            const std::uint8_t *in = &diff_[size_t(top + B + j) * stride];
            const std::uint8_t *gone = &diff_[size_t(top + j) * stride];
            int u = 0;
#if CV_SIMD128
            for (; u < stride; u += 16) {
              cv::v_uint16x8 il, ih, gl, gh;
              cv::v_expand(cv::v_load(in + u), il, ih);
              cv::v_expand(cv::v_load(gone + u), gl, gh);
              cv::v_store(cs + u, cv::v_load(cs + u) + il - gl);
              cv::v_store(cs + u + 8, cv::v_load(cs + u + 8) + ih - gh);
            }
#endif
            for (; u < stride; ++u)
              cs[u] = std::uint16_t(cs[u] + in[u] - gone[u]);
          }
        } else {
          int u = 0;
#if CV_SIMD128
          for (; u < stride; u += 16) {
            cv::v_uint16x8 lo = cv::v_setzero_u16(), hi = cv::v_setzero_u16();
            for (int j = 0; j < B; ++j) {
              cv::v_uint16x8 l, h;
              cv::v_expand(cv::v_load(&diff_[size_t(v0 + j) * stride + u]), l, h);
              lo += l;
              hi += h;
            }
            cv::v_store(cs + u, lo);
            cv::v_store(cs + u + 8, hi);
          }
#endif
          for (; u < stride; ++u) {
            unsigned sum = 0;
            for (int j = 0; j < B; ++j)
              sum += diff_[size_t(v0 + j) * stride + u];
            cs[u] = std::uint16_t(sum);
          }
        }
        top = v0;
        // rowsum_[u]: the block whose left column is u.
        const int nu = pw - B + 1;
        int u = 0;
#if CV_SIMD128
        for (; u < nu; u += 8) {
          cv::v_uint16x8 acc = cv::v_load(cs + u);
          for (int i = 1; i < B; ++i)
            acc += cv::v_load(cs + u + i);
          cv::v_store(rs + u, acc);
        }
#endif
        for (; u < nu; ++u) {
          unsigned sum = 0;
          for (int i = 0; i < B; ++i)
            sum += cs[u + i];
          rs[u] = std::uint16_t(sum);
        }
        for (int j = row.begin; j < row.end; ++j) {
          const std::uint16_t cost = rs[samples_[size_t(j)].offset];
          if (cost < best_cost_[size_t(j)]) {
            best_cost_[size_t(j)] = cost;
            best_k_[size_t(j)] = k;
          }
          cost_sum_[size_t(j)] += cost;
        }
      }
    }
  if (counted == 0)
    return;

  const double block_px = double(B) * B;
  for (size_t j = 0; j < m; ++j) {
    const int best = best_k_[j];
    const int bx = best % D, by = best / D;
    // A best match on the border of the window may lie beyond it.
    if (bx == 0 || by == 0 || bx == D - 1 || by == D - 1)
      continue;
    if ((double(cost_sum_[j]) / counted - best_cost_[j]) / block_px < params_.min_contrast)
      continue;
    const int i = samples_[j].index;
    const int r = i / out.cols, c = i % out.cols;
    const cv::Point p(out.region.x + c * s, out.region.y + r * s);
    const cv::Point2f d(float(bx - R), float(by - R));
    out.vectors[size_t(i)] = d + refine(prev, cur, p, d, half);
    out.valid[size_t(i)] = 1;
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
