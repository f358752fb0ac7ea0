// SPDX-License-Identifier: LGPL-2.1-or-later
// Scores a tracker's output against ground truth: CLEAR MOT (MOTA, ID switches), IDF1, and the
// errors of position, speed and height on the matched frames.
#pragma once

#include "locomotion/synth_truth.hpp"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <vector>

namespace locomotion
{

// One track as the tracker reported it in one frame.
struct ObservedTrack {
  int id = 0;
  Eigen::Vector2d ground = Eigen::Vector2d::Zero(); // m
  double height = 0;                                // m
  double speed = 0;                                 // m/s
  cv::Rect2d bbox;                                  // px (read when matching by box overlap)
};

// How the scoring counts.
struct TrackingScoreParams {
  // A truth and a track closer than this on the ground (m) may match.
  double match_distance_m = 1.0;
  // > 0: match image boxes instead, a pair counting where their intersection over union is at
  // least this (0.5 is the MOT Challenge's rule, for real footage whose truth has only boxes).
  double match_iou = 0;
  // Truth people less visible than this are "don't care": missing them is no miss, and a track
  // on them is no false positive.
  double min_visible = 0.5;
  // Frames from the start left out (the background model is still learning).
  int skip_frames = 0;
};

// Scores over all scored frames.
struct TrackingScores {
  int frames = 0;
  int truths = 0;     // truth detections that count
  int hypotheses = 0; // reported tracks that count
  int misses = 0, false_positives = 0, id_switches = 0;
  double mota = 0; // 1 - (misses + false positives + id switches) / truths
  double idf1 = 0, idp = 0, idr = 0;
  double median_ground_error_m = 0, median_speed_error_mps = 0, median_height_error_m = 0;
};

// Per scored frame, the observed index matched to each truth track (-1: none, or don't care).
using TrackMatches = std::vector<std::vector<int>>;

// Scores observed[i] against truth[i] (same length). Per frame, truths and tracks are matched
// by the Hungarian method on ground distance, keeping last frame's pairs while still in reach
// (CLEAR MOT, Bernardin & Stiefelhagen 2008); IDF1 takes the best one-to-one map of truth ids to
// track ids over the whole sequence (Ristani et al. 2016). With match_iou the cost of a pair is
// 1 − IoU of the boxes. matches, when given, gets one row per truth frame (empty for skipped
// frames). Throws std::invalid_argument when the lengths differ.
TrackingScores score_tracking(const std::vector<TruthFrame> &truth,
                              const std::vector<std::vector<ObservedTrack>> &observed,
                              const TrackingScoreParams &params = {},
                              TrackMatches *matches = nullptr);

// Intersection over union of two boxes (0 when either is empty).
double box_iou(const cv::Rect2d &a, const cv::Rect2d &b);

} // namespace locomotion
