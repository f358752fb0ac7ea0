// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/skeleton.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <stdexcept>

namespace locomotion
{

namespace
{

std::string lower(std::string s)
{
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}

// Accepted names per canonical joint (case-insensitive), most specific first. Conflicts between
// conventions are resolved by order: CMU's "LeftShoulder" is the clavicle when "LeftArm" exists,
// the arm joint itself in the cgspeed CMU release, which has "LeftCollar" for the clavicle.
// Spine is not listed: it is chosen by position (see find_spine).
const std::vector<std::vector<std::string>> &name_candidates()
{
  static const std::vector<std::vector<std::string>> names = {
      {"hips", "hip", "pelvis", "root"},                                       // Hips
      {},                                                                      // Spine
      {"lowerneck", "neck", "neck_01", "neck1"},                               // Neck
      {"head"},                                                                // Head
      {"leftarm", "upperarm_l", "leftupperarm", "l_upperarm", "leftshoulder"}, // LShoulder
      {"leftforearm", "lowerarm_l", "leftelbow", "leftlowerarm", "l_forearm"}, // LElbow
      {"lefthand", "hand_l", "leftwrist", "l_hand"},                           // LWrist
      {"rightarm", "upperarm_r", "rightupperarm", "r_upperarm", "rightshoulder"},
      {"rightforearm", "lowerarm_r", "rightelbow", "rightlowerarm", "r_forearm"},
      {"righthand", "hand_r", "rightwrist", "r_hand"},
      {"leftupleg", "upperleg_l", "lefthip", "leftthigh", "thigh_l"},    // LHip
      {"leftleg", "lowerleg_l", "leftknee", "leftshin", "calf_l"},       // LKnee
      {"leftfoot", "foot_l", "leftankle"},                               // LAnkle
      {"lefttoebase", "toes_l", "lefttoe", "lefttoes", "ball_l"},        // LToe
      {"rightupleg", "upperleg_r", "righthip", "rightthigh", "thigh_r"}, // RHip
      {"rightleg", "lowerleg_r", "rightknee", "rightshin", "calf_r"},
      {"rightfoot", "foot_r", "rightankle"},
      {"righttoebase", "toes_r", "righttoe", "righttoes", "ball_r"},
  };
  return names;
}

int find_by_names(const BvhClip &clip, const std::vector<std::string> &names)
{
  for (const auto &n : names)
    for (int j = 0; j < int(clip.joints.size()); ++j)
      if (!clip.joints[j].end_site && lower(clip.joints[j].name) == n)
        return j;
  return -1;
}

// Skeletons name their spine joints too differently to list (CMU "Spine" is mid back, SFU
// "Spine" sits on the hips), so Spine is the joint on the hips→neck path whose rest distance
// from the hips is closest to half the path.
int find_spine(const BvhClip &clip, int hips, int neck)
{
  std::vector<int> path; // neck up to (excluding) hips
  for (int j = neck; j >= 0 && j != hips; j = clip.joints[j].parent)
    path.push_back(j);
  if (path.empty() || clip.joints[path.back()].parent != hips)
    return -1;
  std::reverse(path.begin(), path.end());
  std::vector<double> dist;
  double d = 0;
  for (int j : path) {
    d += clip.joints[j].offset.norm();
    dist.push_back(d);
  }
  int best = -1;
  double best_err = 1e300;
  for (size_t k = 0; k + 1 < path.size(); ++k) {
    double err = std::abs(dist[k] - d / 2);
    if (err < best_err) {
      best_err = err;
      best = path[k];
    }
  }
  return best;
}

} // namespace

const char *joint_name(Joint j)
{
  static const char *names[] = {"Hips",   "Spine",     "Neck",   "Head",   "LShoulder", "LElbow",
                                "LWrist", "RShoulder", "RElbow", "RWrist", "LHip",      "LKnee",
                                "LAnkle", "LToe",      "RHip",   "RKnee",  "RAnkle",    "RToe"};
  if (int(j) < 0 || int(j) >= kJointCount)
    throw std::invalid_argument("joint_name: invalid Joint " + std::to_string(int(j)));
  return names[int(j)];
}

Joint joint_parent(Joint j)
{
  static const Joint parents[] = {
      Joint::Count,  Joint::Hips,   Joint::Spine,     Joint::Neck,   Joint::Neck,  Joint::LShoulder,
      Joint::LElbow, Joint::Neck,   Joint::RShoulder, Joint::RElbow, Joint::Hips,  Joint::LHip,
      Joint::LKnee,  Joint::LAnkle, Joint::Hips,      Joint::RHip,   Joint::RKnee, Joint::RAnkle};
  if (int(j) < 0 || int(j) >= kJointCount)
    throw std::invalid_argument("joint_parent: invalid Joint " + std::to_string(int(j)));
  return parents[int(j)];
}

const std::vector<std::pair<Joint, Joint>> &skeleton_bones()
{
  static const std::vector<std::pair<Joint, Joint>> bones = [] {
    std::vector<std::pair<Joint, Joint>> b;
    for (int j = 1; j < kJointCount; ++j)
      b.emplace_back(joint_parent(Joint(j)), Joint(j));
    return b;
  }();
  return bones;
}

JointMap map_joints(const BvhClip &clip)
{
  JointMap map;
  map.fill(-1);
  const auto &names = name_candidates();
  for (int j = 0; j < kJointCount; ++j)
    if (Joint(j) != Joint::Spine)
      map[size_t(j)] = find_by_names(clip, names[size_t(j)]);
  if (map[size_t(Joint::Hips)] < 0 && !clip.joints.empty())
    map[size_t(Joint::Hips)] = 0; // the root is the hips in every locomotion skeleton
  if (map[size_t(Joint::Neck)] >= 0)
    map[size_t(Joint::Spine)] =
        find_spine(clip, map[size_t(Joint::Hips)], map[size_t(Joint::Neck)]);
  std::string missing;
  for (int j = 0; j < kJointCount; ++j)
    if (map[size_t(j)] < 0)
      missing += std::string(missing.empty() ? "" : ", ") + joint_name(Joint(j));
  if (!missing.empty()) {
    std::string have;
    for (const auto &j : clip.joints)
      if (!j.end_site)
        have += (have.empty() ? "" : ", ") + j.name;
    throw std::runtime_error(clip.source + ": cannot find the canonical joints " + missing +
                             " in this skeleton (known: CMU, SFU, Bandai-Namco names); the file "
                             "has joints: " +
                             have);
  }
  return map;
}

Pose canonical_pose(const JointMap &map, const std::vector<Eigen::Vector3d> &world)
{
  Pose p;
  for (int j = 0; j < kJointCount; ++j) {
    int k = map[size_t(j)];
    if (k < 0 || k >= int(world.size()))
      throw std::invalid_argument("canonical_pose: joint map does not fit the positions");
    p.joints[size_t(j)] = world[size_t(k)];
  }
  return p;
}

double stature(const BvhClip &clip, const JointMap &map)
{
  double legs = 0;
  for (Joint j : {Joint::LKnee, Joint::LAnkle, Joint::RKnee, Joint::RAnkle})
    legs += clip.joints[size_t(map[size_t(j)])].offset.norm();
  // Mean of the two legs, in metres.
  double leg = legs / 2 * clip.metres_per_unit;
  if (!(leg > 0.3 && leg < 1.5))
    throw std::runtime_error(clip.source + ": the legs (hip to ankle) are " + std::to_string(leg) +
                             " m long, not a person's; check the unit (BvhReadOptions)");
  return leg / (0.530 - 0.039);
}

double knee_flexion(const Pose &pose, bool left)
{
  Joint hip = left ? Joint::LHip : Joint::RHip;
  Joint knee = left ? Joint::LKnee : Joint::RKnee;
  Joint ankle = left ? Joint::LAnkle : Joint::RAnkle;
  Eigen::Vector3d thigh = pose[knee] - pose[hip];
  Eigen::Vector3d shank = pose[ankle] - pose[knee];
  return std::atan2(thigh.cross(shank).norm(), thigh.dot(shank));
}

double hip_flexion(const Pose &body_pose, bool left)
{
  Eigen::Vector3d thigh =
      body_pose[left ? Joint::LKnee : Joint::RKnee] - body_pose[left ? Joint::LHip : Joint::RHip];
  return std::atan2(thigh.x(), -thigh.z());
}

} // namespace locomotion
