// SPDX-License-Identifier: LGPL-2.1-or-later
// The canonical skeleton every model and pose uses, and the map from BVH joint names to it.
#pragma once

#include "locomotion/bvh.hpp"

#include <Eigen/Core>

#include <array>
#include <string>
#include <utility>
#include <vector>

namespace locomotion
{

// Canonical joints. Neck is the base of the neck (shoulder level), Spine the mid back, Head the
// skull joint, Shoulder/Elbow/Wrist the arm joints proper, Hip/Knee/Ankle/Toe the leg joints.
enum class Joint {
  Hips,
  Spine,
  Neck,
  Head,
  LShoulder,
  LElbow,
  LWrist,
  RShoulder,
  RElbow,
  RWrist,
  LHip,
  LKnee,
  LAnkle,
  LToe,
  RHip,
  RKnee,
  RAnkle,
  RToe,
  Count
};

constexpr int kJointCount = int(Joint::Count);

// Name of a canonical joint ("Hips", "LKnee", ...).
const char *joint_name(Joint j);

// Parent of each canonical joint in the canonical tree (Joint::Count for the root Hips).
Joint joint_parent(Joint j);

// Bones as (parent, child) pairs, for drawing skeletons (like keypoint skeleton pairs).
const std::vector<std::pair<Joint, Joint>> &skeleton_bones();

// 3D positions of the canonical joints.
struct Pose {
  std::array<Eigen::Vector3d, kJointCount> joints;

  Pose() { joints.fill(Eigen::Vector3d::Zero()); }
  Eigen::Vector3d &operator[](Joint j) { return joints[size_t(j)]; }
  const Eigen::Vector3d &operator[](Joint j) const { return joints[size_t(j)]; }
};

// For each canonical joint, the index of the BVH joint that plays its role.
using JointMap = std::array<int, kJointCount>;

// Finds the canonical joints in a CMU, Xia (CMU names), SFU or Bandai-Namco style skeleton;
// throws std::runtime_error listing the canonical joints not found and the file's joint names.
JointMap map_joints(const BvhClip &clip);

// The canonical pose (world metres) from a clip's world joint positions.
Pose canonical_pose(const JointMap &map, const std::vector<Eigen::Vector3d> &world);

// Stature in metres estimated from the rest leg length (hip to ankle): Drillis & Contini's
// segment proportions put the hip joint at 0.530 and the ankle at 0.039 of stature.
double stature(const BvhClip &clip, const JointMap &map);

// Knee flexion in radians (0 = straight leg) of the left or right leg.
double knee_flexion(const Pose &pose, bool left);

// Hip flexion in radians in a body-frame pose (x forward, z up): thigh angle forward of straight
// down in the sagittal plane, positive when the knee is ahead of the hip.
double hip_flexion(const Pose &body_pose, bool left);

} // namespace locomotion
