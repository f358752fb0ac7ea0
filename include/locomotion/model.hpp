// SPDX-License-Identifier: LGPL-2.1-or-later
// The locomotion model: mean walk and run cycles and a standing pose, built from motion capture.
#pragma once

#include "locomotion/cycles.hpp"
#include "locomotion/skeleton.hpp"
#include "locomotion/states.hpp"

#include <Eigen/Geometry>

#include <array>
#include <string>
#include <vector>

namespace locomotion
{

// One BVH clip given to the model builder, and the mode it shows.
struct ModelSource {
  std::string path;
  Mode mode = Mode::Walk;
};

// Mean and standard deviation of a per-cycle measure.
struct Stat {
  double mean = 0;
  double std = 0;
};

// Local rotation of every canonical joint relative to its parent (the root's: in the body frame).
using JointRotations = std::array<Eigen::Quaterniond, kJointCount>;

// The CMU acknowledgement stored with every model built from CMU clips.
extern const char *const kCmuAttribution;

// Mean cycles and standing pose on the canonical skeleton. Poses are in the body frame (x
// forward, y left, z up, origin on the floor under the hips) and scale with the person's height.
class LocomotionModel
{
public:
  // File format version written by save() and required by load().
  static constexpr int kVersion = 1;

  // Averages the cycles of every Walk/Run clip and the frames of every Stand clip. At least one
  // clip per mode is required; throws std::runtime_error when a mode has no usable data.
  static LocomotionModel build(const std::vector<ModelSource> &sources,
                               const std::string &attribution, int samples_per_cycle = 64,
                               const CycleParams &params = {});

  // Reads a model written by save(); throws std::runtime_error naming the file and the key.
  static LocomotionModel load(const std::string &path);
  // Parses the JSON text of a model; source names it in error messages.
  static LocomotionModel parse(const std::string &json_text, const std::string &source);
  // Writes the model as compact JSON.
  void save(const std::string &path) const;
  // The JSON text save() writes.
  std::string to_json() const;

  // Mean cycle duration (s), stride length (m) and speed (m/s) over the source cycles of a mode
  // (0 for Stand, except speed: the standing clips' mean root drift).
  double cycle_duration(Mode m) const { return stats(m).duration.mean; }
  double stride_length(Mode m) const { return stats(m).stride.mean; }
  double speed(Mode m) const { return stats(m).speed.mean; }
  Stat cycle_duration_stat(Mode m) const { return stats(m).duration; }
  Stat stride_length_stat(Mode m) const { return stats(m).stride; }
  Stat speed_stat(Mode m) const { return stats(m).speed; }
  // Number of cycles (Walk, Run) or frames (Stand) averaged.
  int sample_count(Mode m) const { return stats(m).count; }

  // Mean stature (m) of the clips' skeletons; poses are stored relative to it.
  double height() const { return height_m_; }
  int samples_per_cycle() const { return samples_; }
  const std::vector<std::string> &sources() const { return sources_; }
  const std::string &attribution() const { return attribution_; }

  // Joint positions at continuous phase φ (wrapped into [0, 1); Stand ignores it) for a
  // person of the given stature, interpolated between samples (slerp).
  Pose pose(Mode m, double phi, double height_m) const;
  // The pose of phase 0..15 (φ = phase / 16).
  Pose phase_pose(Mode m, int phase, double height_m) const;
  // Local joint rotations at φ (identity for the leaf joints Head, wrists and toes).
  JointRotations rotations(Mode m, double phi) const;
  // Height of the hips above the floor at φ for a person of the given stature.
  double root_height(Mode m, double phi, double height_m) const;
  // Offset of a joint from its parent, in the parent's frame, for the given stature (m).
  Eigen::Vector3d offset(Joint j, double height_m) const;
  // Positions from local rotations and root height by forward kinematics on the skeleton.
  Pose forward_kinematics(const JointRotations &rot, double root_height_m, double height_m) const;

private:
  struct ModeStats {
    Stat duration, stride, speed;
    int count = 0;
  };
  struct ModeCurve {
    std::vector<double> root_height;     // per sample, relative to height_m_
    std::vector<JointRotations> samples; // per sample
  };
  const ModeStats &stats(Mode m) const;
  const ModeCurve &curve(Mode m) const;

  double height_m_ = 0;
  int samples_ = 0;
  std::array<Eigen::Vector3d, kJointCount> offsets_; // relative to height_m_
  std::array<ModeStats, 3> stats_;
  std::array<ModeCurve, 3> curves_;
  std::vector<std::string> sources_; // "mode:file name"
  std::string attribution_;
};

// Global rotations of the canonical joints' frames recovered from positions: pelvis and neck
// frames from left-right and up directions, other joints by the minimal rotation that points
// the rest bone at the actual child (bone twist is not observable from positions).
std::array<Eigen::Quaterniond, kJointCount> joint_frames(const Pose &body_pose);

// Local rotations (parent-relative) from the global frames of joint_frames().
JointRotations local_rotations(const std::array<Eigen::Quaterniond, kJointCount> &frames);

// Rotation average by the eigenvector method (Markley et al. 2007): the unit quaternion
// maximising the sum of squared dot products, so q and -q count alike.
Eigen::Quaterniond average_rotation(const std::vector<Eigen::Quaterniond> &qs);

} // namespace locomotion
