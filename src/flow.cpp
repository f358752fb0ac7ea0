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

namespace
{

// Displacements per side of the coarse to fine search's lattice (its contrast test's sample of
// the window): 49 of the 625 of the default window.
constexpr int kLatticeSide = 7;

} // namespace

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
  const int R = params_.search_range, Rc = (R + 1) / 2;
  for (int dy = -R; dy <= R; ++dy)
    for (int dx = -R; dx <= R; ++dx)
      window_.emplace_back(dx, dy);
  // Half resolution: the window again (rounded up to whole coarse pixels).
  for (int dy = -Rc; dy <= Rc; ++dy)
    for (int dx = -Rc; dx <= Rc; ++dx)
      coarse_window_.emplace_back(dx, dy);
  // The lattice: 7 x 7 displacements spread evenly over the window, its corners included (every
  // displacement where the window is that small), in the exhaustive search's order.
  const int n = std::min(2 * R + 1, kLatticeSide);
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      lattice_.emplace_back(int(std::lround(-R + 2.0 * R * b / (n - 1))),
                            int(std::lround(-R + 2.0 * R * a / (n - 1))));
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

bool FlowEstimator::Search::collect(const std::vector<std::uint8_t> &wanted, int n_cols, int n_rows)
{
  samples.clear();
  rows.clear();
  for (int r = 0; r < n_rows; ++r) {
    const int first = int(samples.size());
    for (int c = 0; c < n_cols; ++c)
      if (wanted[size_t(r) * n_cols + c])
        samples.push_back({r * n_cols + c, c});
    if (int(samples.size()) > first)
      rows.push_back({r, first, int(samples.size())});
  }
  return !samples.empty();
}

void FlowEstimator::Search::reset()
{
  // Costs are at most 15 x 15 x 255 < 65535, so the first one searched always replaces this.
  best_cost.assign(samples.size(), std::numeric_limits<std::uint16_t>::max());
  best_k.assign(samples.size(), 0);
  cost_sum.assign(samples.size(), 0);
  counted = 0;
}

// SAD block matching of a grid's samples over a list of displacements. For each displacement d,
// the absolute differences |cur(q) - prev(q - d)| are taken once over the pixels the samples'
// blocks cover (255 where q - d leaves the image; block pixels beyond the image's border repeat
// the nearest pixel's difference), summed down the block's rows in 16 bits, then across its
// columns, and read at the samples, which keep a running best cost, its displacement and the sum
// of all costs: no cost volume is stored. SIMD where OpenCV has it (universal intrinsics); the
// costs are exact integers, so the result does not depend on the order of the sums.
void FlowEstimator::sad_search(const cv::Mat &prev, const cv::Mat &cur, const cv::Rect &work,
                               int block, const std::vector<cv::Point> &displacements, Search &sr)
{
  sr.reset();
  if (sr.samples.empty())
    return;
  const int half = block / 2, B = block, s = sr.step;
  const int W = cur.cols, H = cur.rows;
  const cv::Rect image(0, 0, W, H);
  int c_lo = std::numeric_limits<int>::max(), c_hi = -1;
  for (const Sample &q : sr.samples) {
    c_lo = std::min(c_lo, q.col);
    c_hi = std::max(c_hi, q.col);
  }
  const int r_lo = sr.rows.front().row, r_hi = sr.rows.back().row;
  // The blocks of those samples, in unclamped pixel coordinates: (ox, oy) is the top-left; each
  // row of differences is padded to whole SIMD vectors (the padding's sums are never read).
  const int ox = sr.origin.x + c_lo * s - half, oy = sr.origin.y + r_lo * s - half;
  const int pw = (c_hi - c_lo) * s + B, ph = (r_hi - r_lo) * s + B;
  const int stride = (pw + 15) / 16 * 16;
  diff_.resize(size_t(stride) * ph);
  colsum_.assign(size_t(stride) + 16, 0);
  rowsum_.resize(size_t(stride) + 16);
  left_.resize(sr.samples.size());
  for (size_t j = 0; j < sr.samples.size(); ++j)
    left_[j] = (sr.samples[j].col - c_lo) * s; // the block's left column in rowsum_

  // Padded column u lies at x = clamp(ox + u); the part of the padding inside the image is
  // [u_in0, u_in1).
  const int u_in0 = std::max(0, -ox), u_in1 = std::min(pw, W - ox);
  for (int k = 0; k < int(displacements.size()); ++k) {
    const int dx = displacements[size_t(k)].x, dy = displacements[size_t(k)].y;
    const cv::Rect src = cv::Rect(work.x - dx, work.y - dy, work.width, work.height);
    if ((src & image).area() == 0)
      continue;
    ++sr.counted;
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
    // Block sums at the samples, grid row by grid row. The column sums over the block's rows
    // slide down from one grid row to the next where that adds and removes fewer rows than
    // summing afresh (exact: the sums stay within 16 bits).
    std::uint16_t *cs = colsum_.data(), *rs = rowsum_.data();
    int top = -B; // the first row of the block colsum_ holds
    for (const SampleRow &row : sr.rows) {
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
        const std::uint16_t cost = rs[left_[size_t(j)]];
        if (cost < sr.best_cost[size_t(j)]) {
          sr.best_cost[size_t(j)] = cost;
          sr.best_k[size_t(j)] = k;
        }
        sr.cost_sum[size_t(j)] += cost;
      }
    }
  }
}

void FlowEstimator::accept(const cv::Mat &prev, const cv::Mat &cur, FlowField &out, int i,
                           cv::Point d, double best, double mean)
{
  const int R = params_.search_range, half = params_.block_size / 2;
  // A best match on the border of the window may lie beyond it.
  if (std::abs(d.x) == R || std::abs(d.y) == R)
    return;
  const double block_px = double(params_.block_size) * params_.block_size;
  if ((mean - best) / block_px < params_.min_contrast)
    return;
  const int r = i / out.cols, c = i % out.cols;
  const cv::Point p(out.region.x + c * out.step, out.region.y + r * out.step);
  const cv::Point2f df(float(d.x), float(d.y));
  out.vectors[size_t(i)] = df + refine(prev, cur, p, df, half);
  out.valid[size_t(i)] = 1;
}

// Block matching over the foreground samples only; exhaustive: every displacement of the window.
void FlowEstimator::block_matching(const cv::Mat &prev, const cv::Mat &cur, FlowField &out)
{
  if (params_.search == FlowSearch::CoarseToFine && coarse_to_fine(prev, cur, out))
    return;
  const int half = params_.block_size / 2;
  full_.origin = out.region.tl();
  full_.step = out.step;
  if (!full_.collect(wanted_, out.cols, out.rows))
    return;
  // Pixels the blocks of the region's samples cover: a displacement that moves all of them out
  // of the previous image matches nothing there and is not searched.
  const cv::Rect work = cv::Rect(out.region.x - half, out.region.y - half,
                                 out.region.width + 2 * half, out.region.height + 2 * half) &
                        cv::Rect(0, 0, cur.cols, cur.rows);
  sad_search(prev, cur, work, params_.block_size, window_, full_);
  if (full_.counted == 0)
    return;
  for (size_t j = 0; j < full_.samples.size(); ++j)
    accept(prev, cur, out, full_.samples[j].index, window_[size_t(full_.best_k[j])],
           full_.best_cost[j], double(full_.cost_sum[j]) / full_.counted);
}

namespace
{

// The SAD of the block of cur around p against prev displaced by d, by the rules of
// FlowEstimator::sad_search: 255 where the previous pixel leaves the image, and block pixels
// beyond the image's border take the nearest pixel's difference. So its costs equal that
// search's for the same displacement.
unsigned block_sad(const cv::Mat &prev, const cv::Mat &cur, cv::Point p, cv::Point d, int half)
{
  const int B = 2 * half + 1, W = cur.cols, H = cur.rows;
  const int x0 = p.x - half, y0 = p.y - half, px0 = x0 - d.x, py0 = y0 - d.y;
  if (x0 >= 0 && y0 >= 0 && px0 >= 0 && py0 >= 0 && y0 + B <= H && py0 + B <= H) {
#if CV_SIMD128
    if (x0 + 16 <= W && px0 + 16 <= W) {
      // The first B lanes of each row (B <= 15).
      static const std::uint8_t ones[32] = {255, 255, 255, 255, 255, 255, 255, 255,
                                            255, 255, 255, 255, 255, 255, 255, 255};
      const cv::v_uint8x16 keep = cv::v_load(ones + 16 - B);
      cv::v_uint16x8 lo = cv::v_setzero_u16(), hi = cv::v_setzero_u16();
      for (int y = 0; y < B; ++y) {
        const cv::v_uint8x16 a = cv::v_absdiff(cv::v_load(cur.ptr<std::uint8_t>(y0 + y) + x0),
                                               cv::v_load(prev.ptr<std::uint8_t>(py0 + y) + px0));
        cv::v_uint16x8 l, h;
        cv::v_expand(a & keep, l, h);
        lo += l;
        hi += h;
      }
      return cv::v_reduce_sum(lo + hi);
    }
#endif
    if (x0 + B <= W && px0 + B <= W) {
      unsigned sum = 0;
      for (int y = 0; y < B; ++y) {
        const std::uint8_t *c = cur.ptr<std::uint8_t>(y0 + y) + x0;
        const std::uint8_t *q = prev.ptr<std::uint8_t>(py0 + y) + px0;
        for (int x = 0; x < B; ++x)
          sum += unsigned(std::abs(int(c[x]) - int(q[x])));
      }
      return sum;
    }
  }
  unsigned sum = 0;
  for (int v = 0; v < B; ++v) {
    const int y = std::clamp(y0 + v, 0, H - 1), py = y - d.y;
    for (int u = 0; u < B; ++u) {
      const int x = std::clamp(x0 + u, 0, W - 1), px = x - d.x;
      sum += py < 0 || py >= H || px < 0 || px >= W
                 ? 255u
                 : unsigned(std::abs(int(cur.at<std::uint8_t>(y, x)) -
                                     int(prev.at<std::uint8_t>(py, px))));
    }
  }
  return sum;
}

// A continuous image of this size and type over storage, which grows only when too small.
cv::Mat scratch(cv::Mat &storage, cv::Size size, int type)
{
  const size_t bytes = size_t(size.area()) * CV_ELEM_SIZE(type);
  if (storage.total() < bytes)
    storage.create(1, int(bytes), CV_8UC1);
  return cv::Mat(size, type, storage.data);
}

// Whether displacement a comes before b in the exhaustive search's order (rows of dy, then dx):
// among equal costs that search keeps the first.
bool earlier(cv::Point a, cv::Point b)
{
  return a.y < b.y || (a.y == b.y && a.x < b.x);
}

// Steps of the coarse to fine search's descent: twice the coarse match is within a pixel or two
// of the match it stands for, and the lattice's best within half its spacing.
constexpr int kDescentSteps = 4;

// Moves d (of cost `cost`) to its neighbour of least cost within the window of radius R while
// that is lower (ties: the exhaustive search's order), at most kDescentSteps times.
void descend(const cv::Mat &prev, const cv::Mat &cur, cv::Point p, int half, int R, cv::Point &d,
             unsigned &cost)
{
  for (int steps = 0; steps < kDescentSteps; ++steps) {
    cv::Point next = d;
    unsigned next_cost = cost;
    for (int ny = std::max(-R, d.y - 1); ny <= std::min(R, d.y + 1); ++ny)
      for (int nx = std::max(-R, d.x - 1); nx <= std::min(R, d.x + 1); ++nx) {
        const cv::Point n(nx, ny);
        if (n == d)
          continue;
        const unsigned c = block_sad(prev, cur, p, n, half);
        if (c < next_cost || (c == next_cost && earlier(n, next))) {
          next = n;
          next_cost = c;
        }
      }
    if (next == d)
      return;
    d = next;
    cost = next_cost;
  }
}

} // namespace

// Coarse to fine: (1) every displacement of the window, exhaustively, on both frames at half
// resolution (2 x 2 means), with blocks of about the same extent; (2) a regular lattice of the
// window at full resolution (its mean cost is the contrast test's mean, see below; its best
// is a start); (3) per sample, from twice the coarse match, the lattice's best and zero, a
// descent at full resolution to the neighbouring displacement of least cost until none is
// lower. The accepted match passes the same window-border and contrast tests as the exhaustive
// one.
bool FlowEstimator::coarse_to_fine(const cv::Mat &prev, const cv::Mat &cur, FlowField &out)
{
  const int R = params_.search_range, B = params_.block_size, half = B / 2, s = out.step;
  // Blocks of about the same extent at half resolution, but at least 5 x 5: fewer pixels match
  // fine texture anywhere (with 3 x 3 the coarse match of block size 5 missed often).
  const int coarse_block = std::max(5, ((B + 1) / 2) | 1);
  const cv::Rect image(0, 0, cur.cols, cur.rows);
  full_.origin = out.region.tl();
  full_.step = s;
  if (!full_.collect(wanted_, out.cols, out.rows))
    return true;

  // The frames at half resolution over the samples' blocks and every displacement of the window,
  // from even coordinates (so that coarse pixel (u, v) is the mean of (2u, 2v) to (2u+1, 2v+1)).
  int x_lo = std::numeric_limits<int>::max(), x_hi = std::numeric_limits<int>::min();
  for (const Sample &q : full_.samples) {
    x_lo = std::min(x_lo, q.col);
    x_hi = std::max(x_hi, q.col);
  }
  const int y_lo = full_.rows.front().row, y_hi = full_.rows.back().row;
  const int margin = half + R + 1;
  const int ax0 = std::max(0, out.region.x + x_lo * s - margin) & ~1;
  const int ay0 = std::max(0, out.region.y + y_lo * s - margin) & ~1;
  const int ax1 = std::min(image.width, out.region.x + x_hi * s + margin + 1);
  const int ay1 = std::min(image.height, out.region.y + y_hi * s + margin + 1);
  const cv::Size hs((ax1 - ax0) / 2, (ay1 - ay0) / 2);
  if (hs.width < coarse_block || hs.height < coarse_block)
    return false; // too small to go coarse
  const cv::Rect area(ax0, ay0, hs.width * 2, hs.height * 2);
  cv::Mat hp = scratch(half_prev_buf_, hs, CV_8UC1), hc = scratch(half_cur_buf_, hs, CV_8UC1);
  cv::resize(prev(area), hp, hs, 0, 0, cv::INTER_AREA);
  cv::resize(cur(area), hc, hs, 0, 0, cv::INTER_AREA);

  // The coarse grid: each full-resolution sample's coarse pixel, on a grid of step s / 2 (even
  // steps map exactly) or 1.
  const int cstep = s % 2 == 0 ? s / 2 : 1;
  const cv::Point corigin((out.region.x - ax0) / 2, (out.region.y - ay0) / 2);
  const auto coarse_cell = [&](int i) {
    const int hx = std::min((out.region.x + (i % out.cols) * s - ax0) / 2, hs.width - 1);
    const int hy = std::min((out.region.y + (i / out.cols) * s - ay0) / 2, hs.height - 1);
    return cv::Point((hx - corigin.x) / cstep, (hy - corigin.y) / cstep);
  };
  int ccols = 0, crows = 0;
  for (const Sample &q : full_.samples) {
    const cv::Point cell = coarse_cell(q.index);
    ccols = std::max(ccols, cell.x + 1);
    crows = std::max(crows, cell.y + 1);
  }
  coarse_wanted_.assign(size_t(ccols) * crows, 0);
  coarse_of_.resize(full_.samples.size());
  for (size_t j = 0; j < full_.samples.size(); ++j) {
    const cv::Point cell = coarse_cell(full_.samples[j].index);
    coarse_of_[j] = cell.y * ccols + cell.x;
    coarse_wanted_[size_t(coarse_of_[j])] = 1;
  }
  coarse_.origin = corigin;
  coarse_.step = cstep;
  coarse_.collect(coarse_wanted_, ccols, crows);
  // coarse_slot_: where each coarse grid index sits in coarse_'s samples.
  coarse_slot_.resize(coarse_wanted_.size());
  for (size_t j = 0; j < coarse_.samples.size(); ++j)
    coarse_slot_[size_t(coarse_.samples[j].index)] = int(j);
  // Nothing is left out at this level: its costs only choose where the fine search starts.
  sad_search(hp, hc, cv::Rect(0, 0, hs.width, hs.height), coarse_block, coarse_window_, coarse_);

  // The lattice at full resolution, with the exhaustive search's rule for what is searched.
  const cv::Rect work = cv::Rect(out.region.x - half, out.region.y - half,
                                 out.region.width + 2 * half, out.region.height + 2 * half) &
                        image;
  sad_search(prev, cur, work, B, lattice_, full_);
  if (full_.counted == 0)
    return true;

  for (size_t j = 0; j < full_.samples.size(); ++j) {
    const int i = full_.samples[j].index;
    const cv::Point p(out.region.x + (i % out.cols) * s, out.region.y + (i / out.cols) * s);
    const cv::Point dc =
        coarse_window_[size_t(coarse_.best_k[size_t(coarse_slot_[size_t(coarse_of_[j])])])];
    // Three starts, each descended, the lowest end kept (ties: the exhaustive search's order):
    // twice the coarse match; the lattice's best, where half resolution misled (fine texture);
    // no motion, the background's and a planted foot's, which blocks of a thin moving leg
    // often hold too.
    cv::Point d(std::clamp(2 * dc.x, -R, R), std::clamp(2 * dc.y, -R, R));
    unsigned cost = block_sad(prev, cur, p, d, half);
    descend(prev, cur, p, half, R, d, cost);
    const cv::Point starts[] = {lattice_[size_t(full_.best_k[j])], cv::Point(0, 0)};
    for (const cv::Point start : starts) {
      if (start == d)
        continue;
      cv::Point e = start;
      unsigned e_cost = block_sad(prev, cur, p, e, half);
      descend(prev, cur, p, half, R, e, e_cost);
      if (e_cost < cost || (e_cost == cost && earlier(e, d))) {
        d = e;
        cost = e_cost;
      }
    }
    // The contrast test as the exhaustive search has it: the mean is over the lattice, which
    // samples the whole window evenly (every displacement of a grid over it), so it estimates the
    // mean over all of the window's displacements, not the mean near the match; the threshold
    // keeps its meaning (how much better than a typical displacement the match is).
    accept(prev, cur, out, i, d, cost, double(full_.cost_sum[j]) / full_.counted);
  }
  return true;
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
