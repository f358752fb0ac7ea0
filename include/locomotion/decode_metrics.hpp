// SPDX-License-Identifier: LGPL-2.1-or-later
// Scores a decoder's states (mode and phase per person and frame) against ground truth: mode
// accuracy, the walk/run/stand confusion matrix and the circular phase error.
#pragma once

#include "locomotion/cadence.hpp"
#include "locomotion/synth_truth.hpp"
#include "locomotion/tracker_assignment.hpp"

#include <array>
#include <vector>

namespace locomotion
{

// How the scoring counts. Times are converted to frames with fps.
struct DecodeScoreParams {
  double fps = 25; // frame rate of the scene (s -> frames)
  // Frames within ±change_window_s/2 of a true mode change (the first frame in the new mode) are
  // not scored: the true change instant is itself uncertain by a frame or two.
  double change_window_s = 0.3;
  double skip_first_s = 1.0;     // each decoded track's first second is not scored
  double match_distance_m = 1.0; // truth and decoded tracks match per frame by ground distance
  double min_visible = 0.5;      // truth people less visible are not scored
};

// Circular phase error over the frames where true and decoded mode agree (walk or run).
struct PhaseErrorStats {
  int count = 0;                 // frames scored for phase
  double median = 0, p90 = 0;    // in phases: min(|d| mod 16, 16 - |d| mod 16), linear quantiles
  double exact = 0, within1 = 0; // fractions of count with error 0 and error <= 1
  double within2 = 0;            // fraction with error <= 2
  int half_cycle = 0;            // frames with an error of exactly 8: the legs swapped
};

// Decoded cadence against the true one, over the scored walking and running frames whose mode is
// right, once the truth's cadence is known (CadenceMeter over the true phase, as the decoder
// measures its own) and where the decoded line has a cadence.
struct CadenceStats {
  int count = 0;
  double median_error = 0; // steps per minute
  double within10 = 0;     // fraction within 10 % of the true cadence
};

// Scores over all scored person-frames.
struct DecodeScores {
  int scored = 0;           // matched, scored person-frames
  int unmatched = 0;        // truth person-frames (visible, outside exclusions) with no track
  double mode_accuracy = 0; // over scored frames (0 when none)
  // [true mode][decoded mode], in Mode order: walk, run, stand.
  std::array<std::array<int, kModeCount>, kModeCount> confusion{};
  PhaseErrorStats phase;
  CadenceStats cadence;
  // Reliability of the decoded confidence: per bin of 0.1, the scored frames whose confidence
  // fell in it and how many of them had the true mode.
  std::array<int, 10> confidence_count{}, confidence_right{};
};

// Circular distance between two phases 0-15: 15 vs 0 is 1.
int phase_error(int true_phase, int decoded_phase);

// The q-quantile (0..1) of values by linear interpolation between order statistics (the median
// of 1, 2, 3, 4 is 2.5); 0 for no values.
double quantile(std::vector<double> values, double q);

// For each truth track of a frame, the index of its decoded track or -1: the minimum total ground
// distance one-to-one match (Hungarian) among pairs closer than match_distance_m; a pair with the
// same id wins a tie, so a file scored against itself matches every track to itself.
std::vector<int> match_tracks(const TruthFrame &truth, const TruthFrame &decoded,
                              double match_distance_m, AssignmentSolver &solver);

// Scores decoded against truth, frames paired by their "frame" numbers, which must be the same
// sequence in both (both count buffers from 0); throws std::invalid_argument naming the first
// frame that differs or is missing, or a parameter out of range.
DecodeScores score_decoding(const std::vector<TruthFrame> &truth,
                            const std::vector<TruthFrame> &decoded,
                            const DecodeScoreParams &params = {});

} // namespace locomotion
