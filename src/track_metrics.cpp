// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/track_metrics.hpp"

#include "locomotion/tracker_assignment.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

namespace locomotion
{

namespace
{

double median(std::vector<double> v)
{
  if (v.empty())
    return NAN;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

} // namespace

double box_iou(const cv::Rect2d &a, const cv::Rect2d &b)
{
  const double inter = (a & b).area();
  const double uni = a.area() + b.area() - inter;
  return uni > 0 ? inter / uni : 0.0;
}

TrackingScores score_tracking(const std::vector<TruthFrame> &truth,
                              const std::vector<std::vector<ObservedTrack>> &observed,
                              const TrackingScoreParams &p, TrackMatches *matches)
{
  if (truth.size() != observed.size())
    throw std::invalid_argument("score_tracking: " + std::to_string(truth.size()) +
                                " truth frames but " + std::to_string(observed.size()) +
                                " observed frames");
  TrackingScores s;
  AssignmentSolver solver;
  std::vector<double> cost;
  std::vector<int> match;
  std::map<int, int> last_match;              // truth id -> track id of its last match
  std::map<std::pair<int, int>, int> overlap; // (truth id, track id) -> frames matched in reach
  std::map<int, int> truth_count, track_count;
  std::vector<double> ground_err, speed_err, height_err;
  const double reach2 = p.match_distance_m * p.match_distance_m;
  const bool by_box = p.match_iou > 0;
  // A pair's cost: its ground distance, or 1 − IoU of the boxes; beyond reach it is infinite.
  const auto pair_cost = [&](const TruthTrack &t, const ObservedTrack &o) {
    if (by_box) {
      const double iou = box_iou(cv::Rect2d(t.bbox), o.bbox);
      return iou >= p.match_iou ? 1.0 - iou : INFINITY;
    }
    const double d2 = (t.ground - o.ground).squaredNorm();
    return d2 <= reach2 ? std::sqrt(d2) : INFINITY;
  };
  const double max_cost = by_box ? 1.0 - p.match_iou : p.match_distance_m;
  if (matches)
    matches->assign(truth.size(), {});

  for (size_t f = size_t(std::max(0, p.skip_frames)); f < truth.size(); ++f) {
    ++s.frames;
    const auto &ts = truth[f].tracks;
    const auto &os = observed[f];
    const int rows = int(ts.size()), cols = int(os.size());
    // Keeping last frame's pairs: a kept pair costs nothing, any other pair its distance.
    cost.assign(size_t(rows) * cols, INFINITY);
    for (int i = 0; i < rows; ++i)
      for (int j = 0; j < cols; ++j) {
        const double c = pair_cost(ts[i], os[j]);
        if (!std::isfinite(c))
          continue;
        const auto it = last_match.find(ts[i].id);
        const bool kept = it != last_match.end() && it->second == os[j].id;
        cost[size_t(i) * cols + j] = kept ? 0.0 : c + 1e-6;
      }
    if (rows > 0 && cols > 0)
      solver.solve(cost, rows, cols, max_cost + 1.0, match);
    else
      match.assign(size_t(rows), -1);
    std::vector<char> used(size_t(cols), 0), dont_care_track(size_t(cols), 0);
    if (matches)
      (*matches)[f].assign(size_t(rows), -1);
    for (int i = 0; i < rows; ++i) {
      const bool counts = ts[i].visible >= p.min_visible;
      const int j =
          match[i] >= 0 && std::isfinite(cost[size_t(i) * cols + match[i]]) ? match[i] : -1;
      if (!counts) {
        if (j >= 0)
          dont_care_track[j] = 1;
        continue;
      }
      ++s.truths;
      ++truth_count[ts[i].id];
      if (j < 0) {
        ++s.misses;
        continue;
      }
      used[j] = 1;
      if (matches)
        (*matches)[f][size_t(i)] = j;
      const auto it = last_match.find(ts[i].id);
      if (it != last_match.end() && it->second != os[j].id)
        ++s.id_switches;
      last_match[ts[i].id] = os[j].id;
      ++overlap[{ts[i].id, os[j].id}];
      ground_err.push_back((ts[i].ground - os[j].ground).norm());
      speed_err.push_back(std::abs(ts[i].speed - os[j].speed));
      height_err.push_back(std::abs(ts[i].height - os[j].height));
    }
    for (int j = 0; j < cols; ++j) {
      if (dont_care_track[j])
        continue;
      ++s.hypotheses;
      ++track_count[os[j].id];
      if (!used[j])
        ++s.false_positives;
    }
  }
  s.mota =
      s.truths > 0 ? 1.0 - double(s.misses + s.false_positives + s.id_switches) / s.truths : 0.0;

  // IDF1: the one-to-one map of truth ids to track ids that maximises the frames they share.
  std::vector<int> tids, hids;
  for (const auto &[id, n] : truth_count)
    tids.push_back(id);
  for (const auto &[id, n] : track_count)
    hids.push_back(id);
  double idtp = 0;
  if (!tids.empty() && !hids.empty()) {
    double most = 1;
    for (const auto &[key, n] : overlap)
      most = std::max(most, double(n));
    cost.assign(tids.size() * hids.size(), INFINITY);
    for (size_t i = 0; i < tids.size(); ++i)
      for (size_t j = 0; j < hids.size(); ++j) {
        const auto it = overlap.find({tids[i], hids[j]});
        if (it != overlap.end())
          cost[i * hids.size() + j] = most - it->second;
      }
    solver.solve(cost, int(tids.size()), int(hids.size()), most, match);
    for (size_t i = 0; i < tids.size(); ++i)
      if (match[i] >= 0) {
        const auto it = overlap.find({tids[i], hids[size_t(match[i])]});
        if (it != overlap.end())
          idtp += it->second;
      }
  }
  s.idp = s.hypotheses > 0 ? idtp / s.hypotheses : 0;
  s.idr = s.truths > 0 ? idtp / s.truths : 0;
  s.idf1 = s.truths + s.hypotheses > 0 ? 2 * idtp / (s.truths + s.hypotheses) : 0;
  s.median_ground_error_m = median(ground_err);
  s.median_speed_error_mps = median(speed_err);
  s.median_height_error_m = median(height_err);
  return s;
}

} // namespace locomotion
