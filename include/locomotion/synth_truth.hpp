// SPDX-License-Identifier: LGPL-2.1-or-later
// Ground truth of generated scenes: one JSON Lines record per frame, the schema of the decoder's
// output (design.md "Outputs") plus phi, joints2d and visible.
#pragma once

#include "locomotion/skeleton.hpp"
#include "locomotion/states.hpp"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <istream>
#include <optional>
#include <string>
#include <vector>

namespace locomotion
{

// The true state of one person in one frame.
struct TruthTrack {
  int id = 0;
  cv::Rect bbox; // x, y, w, h (px) of the whole body, clipped to the frame
  Eigen::Vector2d ground = Eigen::Vector2d::Zero(); // hips on the ground (m)
  double height = 0;                                // stature (m)
  double speed = 0;                                 // m/s
  double heading = 0;                               // radians from +X towards +Y
  Mode mode = Mode::Stand;
  int phase = 0;                                 // 0-15 (0 standing)
  int state = kStandState;                       // 0-32
  double confidence = 1.0;                       // always 1 for truth
  double phi = 0;                                // continuous phase in [0, 1)
  std::array<cv::Point2d, kJointCount> joints2d; // canonical joints (Joint order), pixels
  double visible = 1.0; // fraction of the body's pixels seen (in frame, not occluded)
  // Steps per minute, as the decoder's output gives it ("cadence"); NaN where the line has none
  // (truth files: score_decoding measures the true cadence from phi).
  double cadence = NAN;
};

// All people of one frame.
struct TruthFrame {
  int frame = 0;
  std::optional<std::int64_t> pts; // ns
  std::vector<TruthTrack> tracks;
};

// One JSON line (no newline): {"frame", "pts", "tracks": [{"id", "bbox", "ground", "height",
// "speed", "heading", "mode", "phase", "state", "confidence", "phi", "joints2d", "visible"}]}.
// Numbers are rounded (mm, 0.1 mrad, 0.01 px) so the text is stable.
std::string truth_json_line(const TruthFrame &frame);

// Parses a line written by truth_json_line (or the decoder's output, whose extra keys are
// optional); throws std::runtime_error naming source, line number and key.
TruthFrame parse_truth_line(const std::string &line, const std::string &source, int line_number);

// Reads a whole truth (or decoder output) JSON Lines file.
std::vector<TruthFrame> read_truth(const std::string &path);
// Same, from a stream; `source` names it in error messages. Empty lines are skipped.
std::vector<TruthFrame> parse_truth(std::istream &in, const std::string &source);

} // namespace locomotion
