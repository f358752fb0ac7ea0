// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/tracker.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace locomotion
{

namespace
{

void check(bool ok, const std::string &what)
{
  if (!ok)
    throw std::invalid_argument("person tracker: " + what);
}

constexpr double kConfidenceRate = 0.2;

} // namespace

PersonTracker::PersonTracker(const Camera &camera, const TrackerParams &p)
    : camera_(camera), params_(p), detector_(p.detection)
{
  check(p.gate_chi2 > 0 && std::isfinite(p.gate_chi2), "gate_chi2 must be a positive number");
  check(p.gate_max_m > 0, "gate_max_m must be positive (metres)");
  check(p.image_cost >= 0 && std::isfinite(p.image_cost), "image_cost must not be negative");
  check(p.appearance_cost >= 0 && std::isfinite(p.appearance_cost),
        "appearance_cost must not be negative");
  check(p.appearance_rate > 0 && p.appearance_rate <= 1, "appearance_rate must be within (0, 1]");
  check(p.confirm_frames >= 1, "confirm-frames must be at least 1");
  check(p.short_detection_m >= 0 && p.short_detection_px >= 0,
        "short_detection_m and short_detection_px must not be negative");
  check(p.tentative_drop_frames >= 1, "tentative_drop_frames must be at least 1");
  check(std::isfinite(p.drop_seconds) && p.drop_seconds > 0,
        "drop-time must be a positive number of seconds");
  check(p.drop_frames >= 0, "drop-frames must not be negative (0: no limit in frames)");
  check(p.hold_fill > 0 && p.hold_fill <= 1, "hold_fill must be within (0, 1]");
  check(p.standing_speed_mps >= 0, "standing_speed_mps must not be negative");
  check(p.height_frames >= 1, "height_frames must be at least 1");
  check(p.hold_margin >= 0, "hold_margin must not be negative");
  check(p.reacquire_speed_mps >= 0 && p.reacquire_height_m >= 0,
        "reacquire speed and height difference must not be negative");
  // Fails now rather than at the first track if a noise level is bad.
  GroundKalman probe(Eigen::Vector2d::Zero(), p.kalman);
}

void PersonTracker::reset()
{
  entries_.clear();
  tracks_.clear();
  detections_.clear();
  started_ = false;
}

void PersonTracker::update(const cv::Mat &mask, double mask_scale, const std::vector<Blob> &blobs,
                           double t)
{
  update(mask, mask_scale, blobs, t, cv::Mat());
}

void PersonTracker::update(const cv::Mat &mask, double mask_scale, const std::vector<Blob> &blobs,
                           double t, const cv::Mat &frame)
{
  check(std::isfinite(t), "frame time is not a finite number");
  check(!started_ || t > last_t_, "frame time " + std::to_string(t) +
                                      " s does not increase (last " + std::to_string(last_t_) +
                                      " s); call reset() after a seek");
  predict_all(started_ ? t - last_t_ : 0.0);
  // Where the tracked people should be now: their fragments are grouped there first.
  expected_.clear();
  predicted_.clear();
  for (const Entry &e : entries_) {
    const cv::Rect r = upright_box(e.filter.position(), e.track.height_m, e.track.width_m);
    predicted_.push_back(r);
    if (e.track.status != TrackStatus::Tentative && !r.empty())
      expected_.push_back(r);
  }
  detector_.detect(mask, mask_scale, blobs, camera_, expected_, detections_);
  detection_appearance_.resize(detections_.size());
  for (size_t j = 0; j < detections_.size(); ++j)
    detection_appearance_[j] =
        frame.empty() || params_.appearance_cost == 0
            ? Appearance{}
            : appearance_meter_.measure(frame, mask, mask_scale, detections_[j].box);
  associate();
  reacquire(t);

  used_.assign(detections_.size(), 0);
  for (size_t i = 0; i < entries_.size(); ++i) {
    if (match_[i] >= 0) {
      used_[match_[i]] = 1;
      apply_match(entries_[i], detections_[match_[i]], t);
      entries_[i].track.appearance.blend(detection_appearance_[size_t(match_[i])],
                                         params_.appearance_rate);
    } else {
      apply_miss(entries_[i], mask, mask_scale, t);
    }
  }
  entries_.erase(std::remove_if(entries_.begin(), entries_.end(),
                                [&](const Entry &e) {
                                  const Track &k = e.track;
                                  return (k.status == TrackStatus::Tentative &&
                                          k.misses >= params_.tentative_drop_frames) ||
                                         (k.status == TrackStatus::Lost && lost_too_long(e, t));
                                }),
                 entries_.end());
  for (size_t j = 0; j < detections_.size(); ++j) {
    if (used_[j])
      continue;
    const PersonHypothesis &d = detections_[j];
    Entry e{Track{}, GroundKalman(d.ground, params_.kalman), false};
    e.track.id = next_id_++;
    e.track.first_seen = t;
    e.track.height_m = d.height_m;
    e.track.width_m = d.width_m;
    apply_match(e, d, t); // counts the first hit; the filter already starts at d
    e.track.appearance = detection_appearance_[j];
    entries_.push_back(std::move(e));
  }

  tracks_.clear();
  for (Entry &e : entries_) {
    refresh(e);
    tracks_.push_back(e.track);
  }
  last_t_ = t;
  started_ = true;
}

void PersonTracker::predict_all(double dt)
{
  for (Entry &e : entries_) {
    e.filter.predict(dt);
    e.detected = false;
    ++e.track.age;
  }
}

void PersonTracker::associate()
{
  const int rows = static_cast<int>(entries_.size()), cols = static_cast<int>(detections_.size());
  cost_.resize(static_cast<size_t>(rows) * cols);
  const double gate_max2 = params_.gate_max_m * params_.gate_max_m;
  for (int i = 0; i < rows; ++i) {
    const GroundKalman &f = entries_[i].filter;
    const Eigen::Vector2d predicted = f.position();
    for (int j = 0; j < cols; ++j) {
      const Eigen::Vector2d z = measured_ground(entries_[i].track, detections_[j]);
      const double d2 = f.mahalanobis2(z);
      const bool gated = (z - predicted).squaredNorm() > gate_max2 || d2 > params_.gate_chi2;
      const cv::Rect &a = entries_[i].track.box, &b = detections_[j].box;
      const double inter = (a & b).area(), uni = a.area() + b.area() - inter;
      const bool overlaps = uni > 0 && inter / uni >= params_.gate_iou;
      // Where the person should be in the image: the column is measured far better than the
      // depth, so of two people side by side the one the predicted box covers comes first.
      const cv::Rect &p = predicted_[static_cast<size_t>(i)];
      const double p_inter = (p & b).area(), p_uni = p.area() + b.area() - p_inter;
      const double miss = 1 - (p_uni > 0 ? p_inter / p_uni : 0);
      // Overlap in the image admits the pair at the gate's cost: ground matches come first.
      const double colours = params_.appearance_cost * entries_[i].track.appearance.distance(
                                                           detection_appearance_[size_t(j)]);
      cost_[static_cast<size_t>(i) * cols + j] =
          !gated
              ? std::min(d2 + params_.image_cost * miss * miss + colours, params_.gate_chi2 * 0.999)
          : overlaps ? params_.gate_chi2 * 0.999
                     : std::numeric_limits<double>::infinity();
    }
  }
  solver_.solve(cost_, rows, cols, params_.gate_chi2, match_);
}

void PersonTracker::reacquire(double t)
{
  rows_.clear();
  cols_.clear();
  for (size_t i = 0; i < entries_.size(); ++i)
    if (match_[i] < 0 && entries_[i].track.status == TrackStatus::Lost)
      rows_.push_back(static_cast<int>(i));
  if (rows_.empty())
    return;
  used_.assign(detections_.size(), 0);
  for (int j : match_)
    if (j >= 0)
      used_[j] = 1;
  for (size_t j = 0; j < detections_.size(); ++j)
    if (!used_[j])
      cols_.push_back(static_cast<int>(j));
  if (cols_.empty())
    return;
  const int rows = static_cast<int>(rows_.size()), cols = static_cast<int>(cols_.size());
  cost_.assign(static_cast<size_t>(rows) * cols, std::numeric_limits<double>::infinity());
  for (int r = 0; r < rows; ++r) {
    const Entry &e = entries_[rows_[r]];
    const double reach =
        std::min(params_.gate_max_m, params_.reacquire_speed_mps * (t - e.track.last_seen) +
                                         2 * params_.kalman.measurement_m);
    for (int c = 0; c < cols; ++c) {
      const PersonHypothesis &d = detections_[cols_[c]];
      bool feet_lost = false;
      const double dist = (measured_ground(e.track, d, &feet_lost) - e.filter.position()).norm();
      // A detection that lost its feet is shorter by construction; its head still tells.
      const bool height_ok =
          feet_lost || std::abs(d.height_m - e.track.height_m) <= params_.reacquire_height_m;
      if (dist <= reach && height_ok)
        cost_[static_cast<size_t>(r) * cols + c] = dist;
    }
  }
  solver_.solve(cost_, rows, cols, params_.gate_max_m * 1.001, second_match_);
  for (int r = 0; r < rows; ++r)
    if (second_match_[r] >= 0)
      match_[rows_[r]] = cols_[second_match_[r]];
}

Eigen::Vector2d PersonTracker::measured_ground(const Track &k, const PersonHypothesis &d,
                                               bool *feet_lost) const
{
  // Feet lost in the mask (shadow suppression, a leg cut off): stand the known height under the
  // head instead of trusting the blob's bottom.
  // A few pixels of a small person's box come and go with the mask (blur, the clean-up): that
  // is not a lost foot (see short_detection_px).
  const double m_per_px = d.box.height > 0 ? d.height_m / d.box.height : 0.0;
  const double shorter = std::max(params_.short_detection_m, params_.short_detection_px * m_per_px);
  const bool short_one = k.hits >= params_.height_known_hits && d.height_m < k.height_m - shorter;
  if (feet_lost)
    *feet_lost = short_one;
  if (short_one)
    if (const auto under_head = camera_.plane_point(d.head_px, k.height_m))
      return under_head->head<2>();
  return d.ground;
}

void PersonTracker::apply_match(Entry &e, const PersonHypothesis &d, double t)
{
  Track &k = e.track;
  bool feet_lost = false;
  const Eigen::Vector2d z = measured_ground(k, d, &feet_lost);
  if (k.hits > 0) // a new track starts at its detection already
    e.filter.correct(z);
  ++k.hits;
  k.misses = 0;
  k.last_seen = t;
  k.box = d.box;
  e.detected = true;
  // Running mean of the first height_frames measurements, exponential after that.
  const double n = std::min(k.hits, params_.height_frames);
  if (!feet_lost) {
    k.height_m += (d.height_m - k.height_m) / n;
    k.width_m += (d.width_m - k.width_m) / n;
  }
  k.confidence += kConfidenceRate * (1 - k.confidence);
  if ((k.status == TrackStatus::Tentative && k.hits >= params_.confirm_frames) ||
      k.status == TrackStatus::Lost)
    k.status = TrackStatus::Confirmed;
}

bool PersonTracker::lost_too_long(const Entry &e, double t) const
{
  // A hair of tolerance so that 1.2 s at 25 fps is 30 frames, not 31, in floating point.
  return (params_.drop_frames > 0 && e.track.misses >= params_.drop_frames) ||
         t - e.lost_since >= params_.drop_seconds - 1e-9;
}

void PersonTracker::apply_miss(Entry &e, const cv::Mat &mask, double mask_scale, double t)
{
  Track &k = e.track;
  k.confidence *= 1 - kConfidenceRate;
  // A confirmed person whose predicted box is still foreground has not gone (standing, or merged
  // with something in the mask): keep it confirmed so that its region stays held.
  if (k.status == TrackStatus::Confirmed) {
    refresh(e);
    if (foreground_fraction(mask, mask_scale, k.box) >= params_.hold_fill)
      return;
    k.status = TrackStatus::Lost;
    // Lost from the first frame it was missed outside a held box: time spent held, seen or not,
    // does not count.
    e.lost_since = t;
  }
  ++k.misses;
}

void PersonTracker::refresh(Entry &e) const
{
  Track &k = e.track;
  k.ground = e.filter.position();
  k.velocity = e.filter.velocity();
  k.speed_mps = k.velocity.norm();
  if (k.speed_mps >= params_.standing_speed_mps && k.speed_mps > 0) {
    k.heading = std::atan2(k.velocity.y(), k.velocity.x());
    k.heading_known = true;
  }
  const Eigen::Vector3d foot(k.ground.x(), k.ground.y(), 0.0);
  k.foot_px = camera_.project(foot);
  k.head_px = camera_.project(foot + Eigen::Vector3d(0, 0, k.height_m));
  if (e.detected)
    return;
  // Not seen this frame: the box of the predicted person.
  const cv::Rect predicted = upright_box(k.ground, k.height_m, k.width_m);
  if (!predicted.empty())
    k.box = predicted;
}

cv::Rect PersonTracker::upright_box(const Eigen::Vector2d &ground, double height_m,
                                    double width_m) const
{
  const Eigen::Vector3d foot(ground.x(), ground.y(), 0.0);
  const cv::Point2d foot_px = camera_.project(foot);
  const cv::Point2d head_px = camera_.project(foot + Eigen::Vector3d(0, 0, height_m));
  const double half_w = 0.5 * width_m * across_px_per_m(camera_, foot);
  const double x0 = foot_px.x - half_w, x1 = foot_px.x + half_w;
  const double y0 = head_px.y + 0.5, y1 = foot_px.y + 0.5; // outer pixel edges
  if (!(std::isfinite(x0) && std::isfinite(x1) && std::isfinite(y0) && std::isfinite(y1)) ||
      std::max({std::abs(x0), std::abs(x1), std::abs(y0), std::abs(y1)}) > 1e6)
    return {};
  return cv::Rect(
      cv::Point(static_cast<int>(std::lround(x0 + 0.5)), static_cast<int>(std::lround(y0))),
      cv::Point(static_cast<int>(std::lround(x1 + 0.5)), static_cast<int>(std::lround(y1))));
}

std::vector<cv::Rect> PersonTracker::hold_regions() const
{
  std::vector<cv::Rect> out;
  hold_regions(out);
  return out;
}

void PersonTracker::hold_regions(std::vector<cv::Rect> &out) const
{
  out.clear();
  const cv::Rect whole(cv::Point(0, 0), camera_.image_size());
  for (const Track &k : tracks_) {
    if (k.status != TrackStatus::Confirmed)
      continue;
    const int mx = static_cast<int>(std::ceil(params_.hold_margin * k.box.width));
    const int my = static_cast<int>(std::ceil(params_.hold_margin * k.box.height));
    const cv::Rect r =
        cv::Rect(k.box.x - mx, k.box.y - my, k.box.width + 2 * mx, k.box.height + 2 * my) & whole;
    if (!r.empty())
      out.push_back(r);
  }
}

} // namespace locomotion
