#include "locomotion/person_detector.hpp"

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
  check(p.min_width_m > 0 && p.max_width_m >= p.min_width_m,
        "need 0 < min width <= max width (metres)");
  check(p.min_separation_m > 0, "minimum separation of two people must be positive");
  check(p.head_rise_m >= 0 && p.shoulder_half_width_m > 0,
        "head rise must be >= 0 and shoulder half width positive");
  check(p.min_fill >= 0 && p.min_fill <= 1, "minimum fill must be within [0, 1]");
  check(p.expected_inside > 0 && p.expected_inside <= 1,
        "expected-box inside fraction must be within (0, 1]");
  check(p.expected_margin >= 0, "expected-box margin must not be negative");
  check(p.guided_fill_ratio > 0 && p.guided_fill_ratio <= 1,
        "guided fill ratio must be within (0, 1]");
}

bool PersonDetector::height_ok(double h) const
{
  return h >= params_.min_height_m - params_.height_tolerance_m &&
         h <= params_.max_height_m + params_.height_tolerance_m;
}

bool PersonDetector::plausible(const PersonHypothesis &p, double min_fill) const
{
  return height_ok(p.height_m) && p.width_m >= params_.min_width_m &&
         p.width_m <= params_.max_width_m && foreground_fraction(mask_, scale_, p.box) >= min_fill;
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

  const cv::Rect whole(0, 0, frame.width, frame.height);
  fragments_.clear();
  for (const Blob &b : blobs) {
    const cv::Rect r = b.box & whole;
    if (!r.empty())
      fragments_.push_back({r});
  }

  PersonHypothesis h;
  for (Fragment &f : fragments_)
    f.alone_ok = measure(camera, f.box, top_centre_x(f.box), h) && height_ok(h.height_m);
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
    if (whole_ok)
      people.push_back(h);
  }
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
