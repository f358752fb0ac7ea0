// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/person_detector.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

namespace locomotion
{

namespace
{

// Mask pixels covering a frame-pixel box (edges at integer coordinates), clipped to the mask.
cv::Rect to_mask(const cv::Rect &frame_box, double scale, cv::Size mask_size)
{
  const int x0 = static_cast<int>(std::floor(frame_box.x / scale));
  const int y0 = static_cast<int>(std::floor(frame_box.y / scale));
  const int x1 = static_cast<int>(std::ceil((frame_box.x + frame_box.width) / scale));
  const int y1 = static_cast<int>(std::ceil((frame_box.y + frame_box.height) / scale));
  return cv::Rect(x0, y0, x1 - x0, y1 - y0) & cv::Rect(0, 0, mask_size.width, mask_size.height);
}

// Frame-pixel box covered by a mask-pixel box.
cv::Rect to_frame(const cv::Rect &mask_box, double scale)
{
  const int x0 = static_cast<int>(std::lround(mask_box.x * scale));
  const int y0 = static_cast<int>(std::lround(mask_box.y * scale));
  const int x1 = static_cast<int>(std::lround((mask_box.x + mask_box.width) * scale));
  const int y1 = static_cast<int>(std::lround((mask_box.y + mask_box.height) * scale));
  return {x0, y0, x1 - x0, y1 - y0};
}

void check(bool ok, const std::string &what)
{
  if (!ok)
    throw std::invalid_argument("person detector: " + what);
}

} // namespace

double across_px_per_m(const Camera &camera, const Eigen::Vector3d &ground)
{
  Eigen::Vector3d right = camera.rotation().row(0).transpose();
  right.z() = 0;
  if (right.norm() < 1e-9) // camera x axis vertical (rolled 90°): fall back to the vertical
    return camera.pixel_height(ground, 1.0);
  right.normalize();
  return cv::norm(camera.project(ground + 0.5 * right) - camera.project(ground - 0.5 * right));
}

void person_image_heights(const Camera &camera, double height_m, std::vector<double> &rows)
{
  const cv::Size size = camera.image_size();
  rows.assign(static_cast<size_t>(std::max(0, size.height)), 0.0);
  const double x = size.width / 2.0 - 0.5;
  for (int y = 0; y < size.height; ++y) {
    const auto foot = camera.ground_point({x, double(y)});
    if (!foot)
      continue;
    const double h = camera.pixel_height(*foot, height_m);
    if (std::isfinite(h) && h > 0)
      rows[static_cast<size_t>(y)] = h;
  }
}

double foreground_fraction(const cv::Mat &mask, double mask_scale, const cv::Rect &frame_box)
{
  const cv::Rect r = to_mask(frame_box, mask_scale, mask.size());
  if (r.empty())
    return 0;
  // Counting 255s by hand: cv::countNonZero(roi == 255) would allocate a mask per call, and the
  // mask may hold 127 shadow pixels that are not foreground.
  int n = 0;
  for (int y = r.y; y < r.y + r.height; ++y) {
    const uchar *m = mask.ptr<uchar>(y);
    for (int x = r.x; x < r.x + r.width; ++x)
      n += m[x] == kMaskForeground;
  }
  return n / static_cast<double>(r.area());
}

PersonDetector::PersonDetector(const DetectionParams &p) : params_(p)
{
  check(p.min_height_m > 0 && p.max_height_m >= p.min_height_m,
        "need 0 < min-height <= max-height (metres)");
  check(p.height_tolerance_m >= 0 && p.height_tolerance_m < p.min_height_m,
        "height tolerance must be >= 0 and below min-height");
  check(p.height_tolerance_px >= 0, "height tolerance in pixels must not be negative");
  check(p.min_width_m > 0 && p.max_width_m >= p.min_width_m,
        "need 0 < min width <= max width (metres)");
  check(p.min_separation_m > 0, "minimum separation of two people must be positive");
  check(p.head_rise_m >= 0 && p.shoulder_half_width_m > 0,
        "head rise must be >= 0 and shoulder half width positive");
  check(p.min_fill >= 0 && p.min_fill <= 1, "minimum fill must be within [0, 1]");
  check(p.cut_column_fill >= 0 && p.cut_column_fill < 1 && p.trim_column_fill >= 0 &&
            p.trim_column_fill <= p.cut_column_fill,
        "need 0 <= trim column fill <= cut column fill < 1");
  check(p.min_part_width_m >= 0, "minimum width of a part must not be negative");
  check(p.expected_depth_band >= 0 && p.min_expected_gap >= 0,
        "expected depth band and gap must not be negative");
  check(p.expected_inside > 0 && p.expected_inside <= 1,
        "expected-box inside fraction must be within (0, 1]");
  check(p.expected_margin >= 0, "expected-box margin must not be negative");
  check(p.guided_fill_ratio > 0 && p.guided_fill_ratio <= 1,
        "guided fill ratio must be within (0, 1]");
}

bool PersonDetector::height_ok(const PersonHypothesis &h) const
{
  // Metres per frame pixel at the person, from its own measured height and box. In frame
  // pixels, not mask pixels: a coarse mask (bgsub scale) would widen the gate by its scale and
  // let a head and shoulders pass for a person alone.
  const double m_per_px = h.box.height > 0 ? h.height_m / h.box.height : 0.0;
  const double tolerance =
      std::max(params_.height_tolerance_m, params_.height_tolerance_px * m_per_px);
  return h.height_m >= params_.min_height_m - tolerance &&
         h.height_m <= params_.max_height_m + tolerance;
}

bool PersonDetector::plausible(const PersonHypothesis &p, double min_fill) const
{
  return height_ok(p) && p.width_m >= params_.min_width_m && p.width_m <= params_.max_width_m &&
         foreground_fraction(mask_, scale_, p.box) >= min_fill;
}

bool PersonDetector::measure(const Camera &camera, const cv::Rect &box, double head_x,
                             PersonHypothesis &out) const
{
  // Pixel centres are at integer coordinates: the box's outer edges are half a pixel out.
  out.box = box;
  out.head_px = {head_x, box.y - 0.5};
  const double foot_y = box.y + box.height - 0.5;
  // The foot is on the image of the vertical through the head, which leans away from the image
  // centre on a tilted camera: start below the head and shift until the head of a person at
  // that ground point projects onto head_x (three steps reach a small fraction of a pixel).
  double foot_x = head_x;
  std::optional<Eigen::Vector3d> foot;
  for (int step = 0; step < 3; ++step) {
    foot = camera.ground_point({foot_x, foot_y});
    if (!foot)
      return false;
    try {
      out.height_m = camera.height_from({foot_x, foot_y}, out.head_px);
    } catch (const std::invalid_argument &) {
      return false; // a camera looking straight down on the foot point cannot measure height
    }
    if (!std::isfinite(out.height_m))
      return false;
    foot_x += head_x - camera.project(*foot + Eigen::Vector3d(0, 0, out.height_m)).x;
  }
  out.foot_px = {foot_x, foot_y};
  foot = camera.ground_point(out.foot_px);
  if (!foot)
    return false;
  out.ground = foot->head<2>();
  // The box also spans the lean between head and foot, which is not the person's width.
  const double width_px = std::max(1.0, box.width - std::abs(head_x - foot_x));
  out.width_m = width_px / across_px_per_m(camera, *foot);
  return std::isfinite(out.width_m);
}

double PersonDetector::top_centre_x(const cv::Rect &frame_box) const
{
  // Mean column of the foreground in the top tenth of the box: the head.
  const cv::Rect r = to_mask(frame_box, scale_, mask_.size());
  const int rows = std::max(1, r.height / 10);
  double sum = 0;
  int n = 0;
  for (int y = r.y; y < r.y + rows; ++y) {
    const uchar *m = mask_.ptr<uchar>(y);
    for (int x = r.x; x < r.x + r.width; ++x)
      if (m[x] == kMaskForeground) {
        sum += x;
        ++n;
      }
  }
  if (n == 0)
    return frame_box.x + frame_box.width / 2.0 - 0.5;
  return (sum / n + 0.5) * scale_ - 0.5;
}

void PersonDetector::detect(const cv::Mat &mask, double mask_scale, const std::vector<Blob> &blobs,
                            const Camera &camera, std::vector<PersonHypothesis> &people)
{
  static const std::vector<cv::Rect> none;
  detect(mask, mask_scale, blobs, camera, none, people);
}

void PersonDetector::detect(const cv::Mat &mask, double mask_scale, const std::vector<Blob> &blobs,
                            const Camera &camera, const std::vector<cv::Rect> &expected,
                            std::vector<PersonHypothesis> &people)
{
  check(!mask.empty() && mask.type() == CV_8UC1,
        "mask must be a non-empty 8-bit one-channel image");
  check(mask_scale > 0 && std::isfinite(mask_scale), "mask scale must be a positive number");
  const cv::Size frame = camera.image_size();
  check(std::abs(mask.cols - frame.width / mask_scale) < 1.0 + 1e-9 &&
            std::abs(mask.rows - frame.height / mask_scale) < 1.0 + 1e-9,
        "mask of " + std::to_string(mask.cols) + "x" + std::to_string(mask.rows) + " at scale " +
            std::to_string(mask_scale) + " does not cover the camera's " +
            std::to_string(frame.width) + "x" + std::to_string(frame.height) +
            " image; give the scale from mask to frame pixels");
  mask_ = mask;
  scale_ = mask_scale;
  people.clear();
  // Foreground as 0/1 so that column sums count it (shadows, 127, are not foreground).
  cv::threshold(mask_, fg_, kMaskForeground - 1, 1, cv::THRESH_BINARY);
  column_sums_.create(1, mask_.cols, CV_32S);

  const cv::Rect whole(0, 0, frame.width, frame.height);
  fragments_.clear();
  for (const Blob &b : blobs) {
    const cv::Rect r = b.box & whole;
    if (!r.empty())
      fragments_.push_back({r});
  }

  separate(camera);
  PersonHypothesis h;
  for (Fragment &f : fragments_)
    f.alone_ok = measure(camera, f.box, top_centre_x(f.box), h) && height_ok(h);
  if (!expected.empty())
    merge_expected(camera, expected);
  merge_pairs(camera);

  for (const Fragment &f : fragments_) {
    const cv::Rect &r = f.box;
    // A blob cut by the side of the image has an unknown width (a car half in view looks like
    // a person): people are detected once wholly in view.
    if (r.x == 0 || r.x + r.width == frame.width)
      continue;
    if (!measure(camera, r, top_centre_x(r), h))
      continue;
    const size_t before = people.size();
    // Wide enough for two people: look for several heads first.
    const bool whole_ok = plausible(h, fill_needed(f.guided));
    if (h.width_m > 2 * params_.min_separation_m)
      split(camera, r, people);
    // A plausible whole is one person unless it shows several heads; an implausible one (a
    // person beside a car) keeps whatever people its heads give.
    if (people.size() - before >= 2 || (!whole_ok && people.size() > before))
      continue;
    people.resize(before);
    if (!expected.empty() && split_expected(camera, r, expected, people))
      continue;
    people.resize(before);
    if (whole_ok)
      people.push_back(h);
  }
}

cv::Rect PersonDetector::foreground_box(const cv::Rect &roi, int c0, int c1) const
{
  const cv::Rect r = cv::boundingRect(fg_(cv::Rect(roi.x + c0, roi.y, c1 - c0, roi.height)));
  if (r.empty())
    return {};
  return to_frame(r + cv::Point(roi.x + c0, roi.y), scale_);
}

void PersonDetector::separate(const Camera &camera)
{
  if (params_.cut_column_fill <= 0 && params_.trim_column_fill <= 0)
    return;
  pieces_.clear();
  PersonHypothesis h;
  for (const Fragment &f : fragments_) {
    const cv::Rect roi = to_mask(f.box, scale_, mask_.size());
    const auto foot =
        camera.ground_point({f.box.x + f.box.width / 2.0 - 0.5, f.box.y + f.box.height - 0.5});
    if (roi.width < 2 || !foot) {
      pieces_.push_back(f);
      continue;
    }
    const double person_px = camera.pixel_height(*foot, params_.min_height_m) / scale_;
    const double cut = params_.cut_column_fill * person_px;
    const double trim = params_.trim_column_fill * person_px;
    cv::Mat sums = column_sums_.colRange(0, roi.width); // a view: reduce writes in place
    cv::reduce(fg_(roi), sums, 0, cv::REDUCE_SUM, CV_32S);
    const int *n = column_sums_.ptr<int>(0);
    // Runs of body columns, each with its box and whether it is of a person's height.
    runs_.clear();
    for (int c = 0; c < roi.width;) {
      if (n[c] < cut || n[c] == 0) {
        ++c;
        continue;
      }
      const int c0 = c;
      while (c < roi.width && n[c] >= cut && n[c] > 0)
        ++c;
      runs_.push_back({c0, c});
    }
    if (runs_.empty()) { // no body anywhere: leave the whole to the gates
      pieces_.push_back(f);
      continue;
    }
    auto assess = [&](Run &r) {
      r.box = foreground_box(roi, r.c0, r.c1);
      r.person = !r.box.empty() && measure(camera, r.box, top_centre_x(r.box), h) && height_ok(h) &&
                 h.width_m >= params_.min_part_width_m;
    };
    for (Run &r : runs_)
      assess(r);
    // Neighbours of which neither is a person alone are parts of one (a mask hole through a
    // body, the halves of a person behind a pole): join them, gap included.
    for (size_t i = 0; i + 1 < runs_.size();) {
      if (runs_[i].person || runs_[i + 1].person) {
        ++i;
        continue;
      }
      runs_[i].c1 = runs_[i + 1].c1;
      runs_.erase(runs_.begin() + static_cast<long>(i) + 1);
      assess(runs_[i]);
      if (i > 0)
        --i; // the joined run may now join its left neighbour
    }
    // Each part's side reaches out to the cut (the lowest column between it and its neighbour)
    // or the blob's side, over the columns that hold at least the trim fraction.
    const size_t before = pieces_.size();
    for (size_t i = 0; i < runs_.size(); ++i) {
      int lo = 0, hi = roi.width;
      if (i > 0)
        lo = static_cast<int>(std::min_element(n + runs_[i - 1].c1, n + runs_[i].c0) - n) + 1;
      if (i + 1 < runs_.size())
        hi = static_cast<int>(std::min_element(n + runs_[i].c1, n + runs_[i + 1].c0) - n);
      int c0 = runs_[i].c0, c1 = runs_[i].c1;
      while (c0 > lo && n[c0 - 1] >= trim && n[c0 - 1] > 0)
        --c0;
      while (c1 < hi && n[c1] >= trim && n[c1] > 0)
        ++c1;
      // Trimmed columns narrow the box but keep its rows: the feet (the ground position) and
      // the head may lie in them, as a foot out behind a walker does.
      const cv::Rect cols = foreground_box(roi, c0, c1), rows = foreground_box(roi, lo, hi);
      if (!cols.empty())
        pieces_.push_back({cv::Rect(cols.x, rows.y, cols.width, rows.height)});
    }
    // Trimmed to narrower than a person (a thin mask of someone side on, who keeps a foot out
    // there): the whole blob was the person's width.
    if (pieces_.size() == before + 1 && pieces_.back().box != f.box &&
        (!measure(camera, pieces_.back().box, top_centre_x(pieces_.back().box), h) ||
         h.width_m < params_.min_width_m))
      pieces_.back() = f;
  }
  fragments_.swap(pieces_);
}

bool PersonDetector::split_expected(const Camera &camera, const cv::Rect &box,
                                    const std::vector<cv::Rect> &expected,
                                    std::vector<PersonHypothesis> &people)
{
  const cv::Rect roi = to_mask(box, scale_, mask_.size());
  centres_.clear();
  const int bottom = box.y + box.height;
  for (const cv::Rect &e : expected) {
    const double cx = e.x + e.width / 2.0;
    const int overlap = std::min(bottom, e.y + e.height) - std::max(box.y, e.y);
    if (cx >= box.x && cx < box.x + box.width && 2 * overlap >= e.height &&
        std::abs(e.y + e.height - bottom) <= params_.expected_depth_band * e.height)
      centres_.push_back({cx / scale_ - roi.x, e.width / scale_}); // ROI mask columns
  }
  if (centres_.size() < 2 || roi.width < 2)
    return false;
  std::sort(centres_.begin(), centres_.end());
  // Two expected people closer than min_expected_gap of their width are one seen twice, or one
  // behind the other: nothing to split between.
  for (size_t i = 0; i + 1 < centres_.size(); ++i)
    if (centres_[i + 1].first - centres_[i].first <
        params_.min_expected_gap * 0.5 * (centres_[i].second + centres_[i + 1].second))
      return false;
  cv::Mat sums = column_sums_.colRange(0, roi.width);
  cv::reduce(fg_(roi), sums, 0, cv::REDUCE_SUM, CV_32S);
  const int *n = column_sums_.ptr<int>(0);
  PersonHypothesis h;
  int c0 = 0;
  for (size_t i = 0; i < centres_.size(); ++i) {
    int c1 = roi.width;
    if (i + 1 < centres_.size()) {
      const double a = centres_[i].first, b = centres_[i + 1].first, gap = b - a;
      const int lo = std::clamp(static_cast<int>(std::ceil(a + gap / 4)), c0 + 1, roi.width - 1);
      const int hi = std::clamp(static_cast<int>(b - gap / 4) + 1, lo + 1, roi.width);
      // The lowest column, of equals the nearest to the middle (a flat block splits evenly).
      const double mid = 0.5 * (a + b);
      c1 = lo;
      for (int c = lo + 1; c < hi; ++c)
        if (n[c] < n[c1] || (n[c] == n[c1] && std::abs(c - mid) < std::abs(c1 - mid)))
          c1 = c;
    }
    const cv::Rect part = foreground_box(roi, c0, std::max(c1, c0 + 1));
    c0 = c1;
    if (part.empty() || !measure(camera, part, top_centre_x(part), h) ||
        !plausible(h, fill_needed(true)))
      return false;
    people.push_back(h);
  }
  return true;
}

void PersonDetector::merge_expected(const Camera &camera, const std::vector<cv::Rect> &expected)
{
  // Each fragment's owner: the one expected box that holds enough of it (-1: none; -2: several,
  // as where two tracked people cross).
  for (Fragment &f : fragments_) {
    f.owner = -1;
    for (size_t k = 0; k < expected.size(); ++k) {
      const cv::Rect &e = expected[k];
      const int mx = static_cast<int>(std::lround(params_.expected_margin * e.width));
      const int my = static_cast<int>(std::lround(params_.expected_margin * e.height));
      const cv::Rect grown(e.x - mx, e.y - my, e.width + 2 * mx, e.height + 2 * my);
      if ((f.box & grown).area() >= params_.expected_inside * f.box.area())
        f.owner = f.owner == -1 ? static_cast<int>(k) : -2;
    }
  }
  PersonHypothesis h;
  for (int k = 0; k < static_cast<int>(expected.size()); ++k) {
    // The union of the expected person's fragments, unless two of them are people alone.
    cv::Rect u;
    int pieces = 0, whole = 0;
    for (const Fragment &f : fragments_)
      if (f.owner == k) {
        u = pieces++ == 0 ? f.box : (u | f.box);
        whole += f.alone_ok;
      }
    if (pieces < 2 || whole > 1 || !measure(camera, u, top_centre_x(u), h) ||
        !plausible(h, fill_needed(true)))
      continue;
    fragments_.erase(std::remove_if(fragments_.begin(), fragments_.end(),
                                    [k](const Fragment &f) { return f.owner == k; }),
                     fragments_.end());
    fragments_.push_back({u, true, true, -3}); // merged: no longer anyone's piece
  }
}

void PersonDetector::merge_pairs(const Camera &camera)
{
  // Fragments of one person (legs cut from the torso by a background-coloured belt, say) are
  // each too short; merge overlapping pairs whose union is one plausible person.
  PersonHypothesis h;
  for (bool merged = true; merged;) {
    merged = false;
    for (size_t i = 0; i < fragments_.size() && !merged; ++i)
      for (size_t j = i + 1; j < fragments_.size() && !merged; ++j) {
        if (fragments_[i].alone_ok || fragments_[j].alone_ok)
          continue;
        const cv::Rect &a = fragments_[i].box, &b = fragments_[j].box;
        const int overlap = std::min(a.x + a.width, b.x + b.width) - std::max(a.x, b.x);
        if (overlap < 0.5 * std::min(a.width, b.width))
          continue;
        const cv::Rect u = a | b;
        if (!measure(camera, u, top_centre_x(u), h) || !plausible(h, params_.min_fill))
          continue;
        fragments_[i] = {u, true, false, -3};
        fragments_.erase(fragments_.begin() + static_cast<long>(j));
        merged = true;
      }
  }
}

void PersonDetector::split(const Camera &camera, const cv::Rect &box,
                           std::vector<PersonHypothesis> &people)
{
  const cv::Rect roi = to_mask(box, scale_, mask_.size());
  if (roi.width < 3 || roi.height < 3)
    return;
  const auto foot = camera.ground_point({box.x + box.width / 2.0 - 0.5, box.y + box.height - 0.5});
  if (!foot)
    return;
  // Scales at the blob's foot, in mask pixels per metre; people side by side are at one depth.
  const double across = across_px_per_m(camera, *foot) / scale_;
  const double up = camera.pixel_height(*foot, 1.0) / scale_;

  // Top and bottom contour per column; an empty column's top is the ROI's bottom.
  const int w = roi.width, empty = roi.height;
  top_.assign(w, empty);
  bottom_.assign(w, -1);
  for (int y = 0; y < roi.height; ++y) {
    const uchar *m = mask_.ptr<uchar>(roi.y + y) + roi.x;
    for (int c = 0; c < w; ++c)
      if (m[c] == kMaskForeground) {
        top_[c] = std::min(top_[c], y);
        bottom_[c] = y;
      }
  }
  auto top_at = [&](int c) { return c < 0 || c >= w ? empty : top_[c]; };

  // Head candidates: local peaks of the top contour that stand above the shoulders each side.
  const int half_sep = std::max(1, static_cast<int>(params_.min_separation_m * across / 2));
  const int sh_near = static_cast<int>(std::ceil(0.7 * params_.shoulder_half_width_m * across));
  const int sh_far =
      std::max(sh_near + 1, static_cast<int>(params_.shoulder_half_width_m * across));
  const double rise = params_.head_rise_m * up;
  heads_.clear();
  for (int c = 0; c < w; ++c) {
    if (top_[c] == empty)
      continue;
    bool peak = true;
    for (int k = c - half_sep; k <= c + half_sep && peak; ++k)
      peak = top_at(k) >= top_[c];
    if (!peak)
      continue;
    int end = c; // a flat peak counts once, at its middle
    while (end + 1 < w && top_[end + 1] == top_[c])
      ++end;
    const int centre = (c + end) / 2;
    int left = empty, right = empty;
    for (int k = centre - sh_far; k <= centre - sh_near; ++k)
      left = std::min(left, top_at(k));
    for (int k = centre + sh_near; k <= centre + sh_far; ++k)
      right = std::min(right, top_at(k));
    if (left - top_[c] >= rise && right - top_[c] >= rise)
      heads_.push_back(centre);
    c = end;
  }
  // Keep the highest of heads closer than the minimum separation.
  std::sort(heads_.begin(), heads_.end(), [&](int a, int b) { return top_[a] < top_[b]; });
  const int sep = 2 * half_sep;
  size_t kept = 0;
  for (size_t i = 0; i < heads_.size(); ++i) {
    bool far = true;
    for (size_t k = 0; k < kept && far; ++k)
      far = std::abs(heads_[i] - heads_[k]) >= sep;
    if (far)
      heads_[kept++] = heads_[i];
  }
  heads_.resize(kept);
  if (heads_.empty())
    return;
  std::sort(heads_.begin(), heads_.end());

  // Each person owns the columns up to the lowest point of the contour between two heads.
  int start = 0;
  PersonHypothesis h;
  for (size_t i = 0; i < heads_.size(); ++i) {
    int end = w;
    if (i + 1 < heads_.size()) {
      int valley = heads_[i];
      for (int c = heads_[i]; c <= heads_[i + 1]; ++c)
        if (top_[c] > top_[valley])
          valley = c;
      end = valley;
    }
    // A person spans at most max_width_m around the head (the rest is something else).
    const int reach = static_cast<int>(0.5 * params_.max_width_m * across);
    const int c0 = std::max(start, heads_[i] - reach), c1 = std::min(end, heads_[i] + reach + 1);
    start = end;
    int y0 = empty, y1 = -1;
    for (int c = c0; c < c1; ++c) {
      y0 = std::min(y0, top_[c]);
      y1 = std::max(y1, bottom_[c]);
    }
    if (y1 < y0)
      continue;
    const cv::Rect frame_box = to_frame({roi.x + c0, roi.y + y0, c1 - c0, y1 - y0 + 1}, scale_);
    const double head_x = (roi.x + heads_[i] + 0.5) * scale_ - 0.5;
    if (measure(camera, frame_box, head_x, h) && plausible(h, params_.min_fill))
      people.push_back(h);
  }
}

} // namespace locomotion
