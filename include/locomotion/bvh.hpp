// SPDX-License-Identifier: LGPL-2.1-or-later
// BVH motion capture: reader (any channel order, unit and up axis) and forward kinematics.
#pragma once

#include <Eigen/Geometry>

#include <optional>
#include <string>
#include <vector>

namespace locomotion
{

// A signed coordinate axis of a BVH file's frame.
enum class Axis { PosX, NegX, PosY, NegY, PosZ, NegZ };

// One BVH channel: a translation or a rotation about a file axis.
enum class Channel { Xposition, Yposition, Zposition, Xrotation, Yrotation, Zrotation };

// Overrides of what the reader would otherwise detect from the skeleton.
struct BvhReadOptions {
  std::optional<double> metres_per_unit;
  std::optional<Axis> up;
};

// One node of the BVH hierarchy (a JOINT, the ROOT, or an End Site without channels).
struct BvhJoint {
  std::string name;                                 // End Sites are named "<parent>_End"
  int parent = -1;                                  // index into BvhClip::joints; -1 for the root
  Eigen::Vector3d offset = Eigen::Vector3d::Zero(); // file units, parent frame
  std::vector<Channel> channels;
  int first_channel = 0; // column of the first channel in BvhClip::motion
  bool end_site = false;
};

// A parsed BVH file with its detected (or given) unit and up axis.
struct BvhClip {
  std::string source;           // file name, for messages
  std::vector<BvhJoint> joints; // parents always before children
  int channel_count = 0;
  double frame_time = 0.0;                 // seconds
  std::vector<std::vector<double>> motion; // frames × channels, file values
  double metres_per_unit = 1.0;
  Axis up = Axis::PosZ;
  // Largest vertical extent of the posed joints (a little less than stature: joints and end
  // sites sit inside the body); used to detect the unit.
  double extent_m = 0.0;

  int frame_count() const { return int(motion.size()); }
  double duration() const { return frame_count() > 1 ? (frame_count() - 1) * frame_time : 0.0; }
  // Index of the joint called name, or -1.
  int find(const std::string &name) const;
};

// Local transforms of every joint at one instant, in file units and axes.
struct BvhFrame {
  std::vector<Eigen::Quaterniond> rotation;
  std::vector<Eigen::Vector3d> translation;
};

// Parses BVH text; source names the text in error messages (which also give the line number).
BvhClip parse_bvh(const std::string &text, const BvhReadOptions &options = {},
                  const std::string &source = "<string>");

// Reads a BVH file; throws std::runtime_error naming the file if it cannot be opened or parsed.
BvhClip read_bvh(const std::string &path, const BvhReadOptions &options = {});

// Local transforms of frame i (0 <= i < frame_count()).
BvhFrame bvh_frame(const BvhClip &clip, int frame);

// Local transforms at time t seconds: slerp of rotations, lerp of translations, clamped to the
// clip.
BvhFrame bvh_frame_at(const BvhClip &clip, double t);

// World positions of every joint (metres, world frame: Z up, right-handed) for given transforms.
std::vector<Eigen::Vector3d> world_positions(const BvhClip &clip, const BvhFrame &frame);

// World positions of every joint at frame i.
std::vector<Eigen::Vector3d> world_positions(const BvhClip &clip, int frame);

// World positions of every joint at time t seconds, interpolated between frames.
std::vector<Eigen::Vector3d> world_positions_at(const BvhClip &clip, double t);

// The rotation taking the file's frame to the world frame (file up axis to +Z).
Eigen::Quaterniond file_to_world(Axis up);

// "+X", "-Y", ...
const char *axis_name(Axis a);

} // namespace locomotion
