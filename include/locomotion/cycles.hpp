// SPDX-License-Identifier: LGPL-2.1-or-later
// Gait cycles of a motion clip: body frame, cutting at the phase origin, time normalisation.
#pragma once

#include "locomotion/bvh.hpp"
#include "locomotion/skeleton.hpp"
#include "locomotion/states.hpp"

#include <Eigen/Core>

#include <vector>

namespace locomotion
{

// Settings of cycle extraction; the defaults suit walking and running.
struct CycleParams {
  int samples = 64;              // time-normalised poses per cycle
  double heading_window_s = 0.5; // root velocity is averaged over this window for the heading
  // Below this smoothed root speed (m/s) the heading is not updated (the last one is kept).
  double heading_min_speed = 0.1;
  // The ankles' forward separation must exceed this (m) either way before a leg crossing counts:
  // hysteresis against jitter around zero while standing or shuffling.
  double crossing_hysteresis_m = 0.02;
  double min_duration_s = 0.4; // plausible cycle durations (walk ~1.1 s, run ~0.7 s)
  double max_duration_s = 2.0;
  double min_speed = 0.3;   // m/s; slower "cycles" are shuffling, not walking or running
  double min_step_m = 0.15; // each way, the ankles must separate at least this far
  // The floor is this far below the 5th percentile of the lowest foot joint: foot joints (ankle,
  // toe base) sit above the sole, and files disagree by a few cm on where the floor is.
  double foot_joint_clearance_m = 0.03;
};

// A clip's canonical joints per frame with its ground path and heading.
struct BodyTrack {
  std::vector<double> time;             // s
  std::vector<Pose> world;              // canonical joints, world frame (m, Z up)
  std::vector<Eigen::Vector2d> ground;  // hips projected on the ground
  std::vector<Eigen::Vector2d> heading; // unit vectors on the ground plane
  std::vector<double> speed;            // smoothed horizontal root speed (m/s)
  std::vector<double> phase_signal;     // heading · (right ankle − left ankle) (m)
  double floor_z = 0.0;                 // estimated floor height in the world frame
  double stature_m = 0.0;               // see stature()
};

// One gait cycle: from a leg crossing to the next crossing of the same kind.
struct Cycle {
  double start_time = 0; // s, within the clip
  double end_time = 0;
  double start_phase = 0;   // φ at start_time: 0 (phase origin) or 0.5 (left passes right)
  double duration = 0;      // s
  double stride_length = 0; // hips ground distance over the cycle (m)
  double speed = 0;         // stride_length / duration (m/s)
  // Poses at φ = k / samples (φ = 0 at the phase origin) in the body frame: x forward, y left, z
  // up, origin on the floor under the hips.
  std::vector<Pose> poses;
};

// Tracks the canonical joints of a clip (throws as map_joints does for unknown skeletons).
BodyTrack body_track(const BvhClip &clip, const CycleParams &params = {});

// Facing direction of the pelvis on the ground (forward = left-hip direction turned -90°).
Eigen::Vector2d pelvis_facing(const Pose &pose);

// Expresses a world pose in the body frame given by the ground origin, heading and floor.
Pose to_body_frame(const Pose &world, const Eigen::Vector2d &origin, const Eigen::Vector2d &heading,
                   double floor_z);

// The complete, plausible gait cycles of a clip, time-normalised.
std::vector<Cycle> extract_cycles(const BvhClip &clip, const CycleParams &params = {});

// A label per frame: `moving` inside a found cycle or wherever the smoothed root speed reaches
// stand_speed (starts and stops), Stand elsewhere.
std::vector<Mode> label_modes(const BodyTrack &track, const std::vector<Cycle> &cycles, Mode moving,
                              double stand_speed = 0.25);

} // namespace locomotion
