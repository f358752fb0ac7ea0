// SPDX-License-Identifier: LGPL-2.1-or-later
// Motion of the scene generator's people: BVH clips looped at whole cycles and moved along paths.
#pragma once

#include "locomotion/bvh.hpp"
#include "locomotion/skeleton.hpp"
#include "locomotion/states.hpp"
#include "locomotion/synth_scene.hpp"

#include <Eigen/Core>

#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace locomotion
{

// A BVH clip prepared to play in a seamless loop, in the body frame (x forward, y left, z up,
// floor at z = 0, origin under the hips).
class ClipLoop
{
public:
  // Walk and run clips are cut at their longest run of whole gait cycles (phase origin to phase
  // origin); stand clips at the frame most like the first in the second half of the clip. The
  // small mismatch left at the seam is spread linearly over the loop. Throws std::runtime_error
  // naming the clip if a walk or run clip has no complete cycle.
  ClipLoop(const std::string &path, Mode mode);

  Mode mode() const { return mode_; }
  // Loop duration (s of clip time).
  double length() const { return t1_ - t0_; }
  // Stature of the clip's skeleton (m).
  double stature() const { return stature_; }
  // Whole cycles in the loop (0 for stand).
  int cycles() const { return int(origins_.size()); }
  // Mean cycle duration (s; 0 for stand).
  double cycle_duration() const { return cycles() ? length() / cycles() : 0.0; }
  // Mean forward root speed (m/s at the clip's stature; 0 for stand).
  double speed() const { return loop_distance_ / length(); }
  // Body-frame pose at loop time tau (any value; wrapped into the loop).
  Pose pose(double tau) const;
  // Forward root distance (m at the clip's stature) from loop time 0 to tau >= 0, across wraps.
  double distance(double tau) const;
  // Continuous phase φ in [0, 1) at loop time tau (0 for stand).
  double phi(double tau) const;
  // The first loop time in [0, length()) at which φ equals phi0 (0 for stand).
  double time_of_phi(double phi0) const;

private:
  double wrap(double tau) const;
  Pose raw_pose(double t) const; // body-frame pose at clip time t, before seam correction

  Mode mode_;
  BvhClip clip_;
  JointMap map_;
  double stature_ = 0, floor_z_ = 0;
  double t0_ = 0, t1_ = 0;               // loop span in clip time
  std::vector<Eigen::Vector2d> heading_; // per clip frame (walk/run)
  std::vector<double> forward_;          // cumulative forward root distance per clip frame
  Eigen::Vector2d stand_origin_, stand_facing_;
  double loop_distance_ = 0;
  std::vector<double> origins_; // phase-origin times within [t0_, t1_)
  Pose seam_;                   // pose(t1_) - pose(t0_), spread over the loop
};

// Loads each clip once per (path, mode) and keeps it for every person that uses it.
class ClipLibrary
{
public:
  const ClipLoop &get(const std::string &path, Mode mode);

private:
  std::map<std::pair<std::string, int>, std::unique_ptr<ClipLoop>> loops_;
};

// A person at one frame: where they are, their pose and their true labels.
struct PersonState {
  bool present = false; // false before start_time and after the last segment
  Pose world;           // canonical joints, world frame (m)
  Eigen::Vector2d ground = Eigen::Vector2d::Zero(); // hips on the ground (m)
  double heading = 0;                               // radians from +X towards +Y
  double speed = 0;                                 // mean speed of the current motion (m/s)
  Mode mode = Mode::Stand;
  double phi = 0; // continuous phase (0 while standing)
  int segment = -1;
};

// The states of a person at every frame of a scene (frame i at time i / fps).
std::vector<PersonState> simulate_person(const ScenePerson &person, const Scene &scene,
                                         ClipLibrary &clips);

} // namespace locomotion
