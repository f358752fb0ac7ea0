// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/decode_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

namespace locomotion
{

namespace
{

void check_params(const DecodeScoreParams &p)
{
  auto fail = [](const std::string &what) {
    throw std::invalid_argument("score_decoding: " + what);
  };
  if (!(p.fps > 0) || !std::isfinite(p.fps))
    fail("fps must be a positive frame rate, got " + std::to_string(p.fps));
  if (!(p.change_window_s >= 0) || !std::isfinite(p.change_window_s))
    fail("change_window_s must be zero or more seconds, got " + std::to_string(p.change_window_s));
  if (!(p.skip_first_s >= 0) || !std::isfinite(p.skip_first_s))
    fail("skip_first_s must be zero or more seconds, got " + std::to_string(p.skip_first_s));
  if (!(p.match_distance_m > 0) || !std::isfinite(p.match_distance_m))
    fail("match_distance_m must be a positive distance, got " + std::to_string(p.match_distance_m));
}

void check_pairing(const std::vector<TruthFrame> &truth, const std::vector<TruthFrame> &decoded)
{
  const size_t n = std::min(truth.size(), decoded.size());
  for (size_t i = 0; i < n; ++i)
    if (truth[i].frame != decoded[i].frame)
      throw std::invalid_argument(
          "score_decoding: line " + std::to_string(i + 1) + " is frame " +
          std::to_string(truth[i].frame) + " in the truth but frame " +
          std::to_string(decoded[i].frame) +
          " in the decoded file; the decoder must write one line per buffer, every frame, "
          "counting from 0 like the truth");
  if (truth.size() != decoded.size()) {
    const bool decoded_short = decoded.size() < truth.size();
    const TruthFrame &first_extra = decoded_short ? truth[n] : decoded[n];
    throw std::invalid_argument("score_decoding: the truth has " + std::to_string(truth.size()) +
                                " frames but the decoded file " + std::to_string(decoded.size()) +
                                "; frame " + std::to_string(first_extra.frame) +
                                " is missing from the " +
                                (decoded_short ? "decoded file (was the stream cut short?)"
                                               : "truth (was it rendered from another scene?)"));
  }
}

// Frames of each truth person where the mode differs from the previous frame's.
std::map<int, std::vector<int>> mode_changes(const std::vector<TruthFrame> &truth)
{
  std::map<int, std::vector<int>> changes;
  std::map<int, Mode> last;
  for (const TruthFrame &f : truth)
    for (const TruthTrack &t : f.tracks) {
      const auto it = last.find(t.id);
      if (it != last.end() && it->second != t.mode)
        changes[t.id].push_back(f.frame);
      last[t.id] = t.mode;
    }
  return changes;
}

bool near_change(const std::vector<int> &changes, int frame, double half_window_frames)
{
  for (int c : changes)
    if (std::abs(frame - c) <= half_window_frames + 1e-9)
      return true;
  return false;
}

} // namespace

int phase_error(int true_phase, int decoded_phase)
{
  const int d = std::abs(true_phase - decoded_phase) % kPhases;
  return std::min(d, kPhases - d);
}

double quantile(std::vector<double> values, double q)
{
  if (values.empty())
    return 0;
  std::sort(values.begin(), values.end());
  const double x = std::clamp(q, 0.0, 1.0) * double(values.size() - 1);
  const size_t i = size_t(std::floor(x));
  const size_t k = std::min(i + 1, values.size() - 1);
  return values[i] + (x - double(i)) * (values[k] - values[i]);
}

std::vector<int> match_tracks(const TruthFrame &truth, const TruthFrame &decoded,
                              double match_distance_m, AssignmentSolver &solver)
{
  const int rows = int(truth.tracks.size()), cols = int(decoded.tracks.size());
  std::vector<int> match(size_t(rows), -1);
  if (rows == 0 || cols == 0)
    return match;
  // Other ids cost a millimetre more, so equal ids win ties (a file against itself).
  constexpr double kOtherId = 1e-3;
  std::vector<double> cost(size_t(rows) * size_t(cols), INFINITY);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) {
      const double d = (truth.tracks[size_t(i)].ground - decoded.tracks[size_t(j)].ground).norm();
      if (d <= match_distance_m)
        cost[size_t(i) * cols + j] =
            d + (truth.tracks[size_t(i)].id == decoded.tracks[size_t(j)].id ? 0.0 : kOtherId);
    }
  solver.solve(cost, rows, cols, match_distance_m + 2 * kOtherId, match);
  for (int i = 0; i < rows; ++i)
    if (match[size_t(i)] >= 0 && !std::isfinite(cost[size_t(i) * cols + match[size_t(i)]]))
      match[size_t(i)] = -1;
  return match;
}

DecodeScores score_decoding(const std::vector<TruthFrame> &truth,
                            const std::vector<TruthFrame> &decoded, const DecodeScoreParams &p)
{
  check_params(p);
  check_pairing(truth, decoded);
  const auto changes = mode_changes(truth);
  const double half_window = p.change_window_s / 2 * p.fps;
  const double skip_frames = p.skip_first_s * p.fps;
  const std::vector<int> no_changes;

  DecodeScores s;
  AssignmentSolver solver;
  std::map<int, int> first_seen; // decoded id -> first frame it appears in
  std::vector<double> phase_errors, cadence_errors;
  int mode_right = 0, exact = 0, within1 = 0, within2 = 0, cadence_close = 0;
  // The true cadence of each person, measured as the decoder measures its own.
  std::map<int, CadenceMeter> true_cadence;
  const int cadence_window = std::max(2, int(std::lround(2.0 * p.fps)));
  const int cadence_min = std::clamp(int(std::lround(0.5 * p.fps)), 2, cadence_window);
  for (size_t f = 0; f < truth.size(); ++f) {
    const TruthFrame &tf = truth[f];
    const TruthFrame &df = decoded[f];
    for (const TruthTrack &d : df.tracks)
      first_seen.emplace(d.id, df.frame);
    const std::vector<int> match = match_tracks(tf, df, p.match_distance_m, solver);
    for (size_t i = 0; i < tf.tracks.size(); ++i) {
      const TruthTrack &t = tf.tracks[i];
      auto meter = true_cadence.find(t.id);
      if (meter == true_cadence.end())
        meter = true_cadence.emplace(t.id, CadenceMeter(cadence_window, cadence_min)).first;
      const double cadence = meter->second.push(tf.frame, t.mode != Mode::Stand, t.phi, p.fps);
      if (t.visible < p.min_visible)
        continue;
      const auto ch = changes.find(t.id);
      if (near_change(ch == changes.end() ? no_changes : ch->second, tf.frame, half_window))
        continue;
      if (match[i] < 0) {
        ++s.unmatched;
        continue;
      }
      const TruthTrack &d = df.tracks[size_t(match[i])];
      if (df.frame - first_seen.at(d.id) < skip_frames - 1e-9)
        continue;
      ++s.scored;
      ++s.confusion[size_t(t.mode)][size_t(d.mode)];
      if (std::isfinite(d.confidence)) {
        const size_t bin = size_t(std::clamp(int(d.confidence * 10), 0, 9));
        ++s.confidence_count[bin];
        s.confidence_right[bin] += t.mode == d.mode;
      }
      if (t.mode != d.mode)
        continue;
      ++mode_right;
      if (t.mode == Mode::Stand)
        continue;
      const int e = phase_error(t.phase, d.phase);
      phase_errors.push_back(double(e));
      exact += e == 0;
      within1 += e <= 1;
      within2 += e <= 2;
      s.phase.half_cycle += e == kPhases / 2;
      if (cadence > 0 && std::isfinite(d.cadence)) {
        cadence_errors.push_back(std::abs(d.cadence - cadence));
        cadence_close += cadence_errors.back() <= 0.1 * cadence;
      }
    }
  }
  s.mode_accuracy = s.scored > 0 ? double(mode_right) / s.scored : 0.0;
  s.phase.count = int(phase_errors.size());
  if (s.phase.count > 0) {
    s.phase.median = quantile(phase_errors, 0.5);
    s.phase.p90 = quantile(phase_errors, 0.9);
    s.phase.exact = double(exact) / s.phase.count;
    s.phase.within1 = double(within1) / s.phase.count;
    s.phase.within2 = double(within2) / s.phase.count;
  }
  s.cadence.count = int(cadence_errors.size());
  if (s.cadence.count > 0) {
    s.cadence.median_error = quantile(cadence_errors, 0.5);
    s.cadence.within10 = double(cadence_close) / s.cadence.count;
  }
  return s;
}

} // namespace locomotion
