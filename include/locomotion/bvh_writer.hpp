// SPDX-License-Identifier: LGPL-2.1-or-later
// BVH export of a track's recovered motion: the model's canonical skeleton driven by the decoded
// mode, phase, ground path and heading, so it opens in Blender or any animation tool.
#pragma once

#include "locomotion/decoder.hpp"
#include "locomotion/model.hpp"
#include "locomotion/states.hpp"

#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace locomotion
{

// One frame of a track's recovered motion.
struct BvhTrackFrame {
  Mode mode = Mode::Stand;
  double phi = 0;                                   // continuous phase in [0, 1) (ignored standing)
  Eigen::Vector2d ground = Eigen::Vector2d::Zero(); // on the ground plane (m)
  double heading = 0;                               // radians from +X towards +Y
};

// The rotation from the world frame (Z up, heading 0 along +X) to the written BVH file's axes
// (Y up, heading 0 facing +Z, the person's left along +X): world (x, y, z) -> file (y, z, x).
Eigen::Quaterniond bvh_from_world();

// BVH text of a track's motion: the canonical skeleton of the model at the given stature with CMU
// joint names and End Sites, in metres, Y up, facing +Z in the rest pose (limbs hanging down);
// root channels "Xposition Yposition Zposition Yrotation Xrotation Zrotation" along the ground
// path, joints "Zrotation Yrotation Xrotation" (degrees, continuous from frame to frame) from
// model.rotations(mode, phi). Throws
// std::invalid_argument for no frames, a non-positive frame time or height, or non-finite values.
std::string bvh_text(const LocomotionModel &model, double height_m, double frame_time_s,
                     const std::vector<BvhTrackFrame> &frames);

// Writes bvh_text to path through a temporary file in the same folder renamed over it, so that
// path holds either the whole text or what it held before; throws std::runtime_error naming the
// path if it cannot be written.
void write_bvh(const std::string &path, const LocomotionModel &model, double height_m,
               double frame_time_s, const std::vector<BvhTrackFrame> &frames);

// The BVH file of track `id` under a path pattern: "%u" in it is replaced by the id; without one,
// "-ID" goes before the file name's extension (or at its end when it has none).
std::string bvh_track_path(const std::string &pattern, int id);

// A BVH file written for one track.
struct BvhTrackFile {
  int track_id = 0;
  std::string path;
  size_t frames = 0;
};

// One BVH file per track of a whole-sequence decoding (LocomotionDecoder::whole_sequence), named
// bvh_track_path(pattern, id): the track's frames in order, 1/fps s apart, the skeleton at the
// median of the track's measured heights clamped to 1.0-2.3 m (a tracker's height outside is a
// bad measurement, not a person). Each file is written by write_bvh, so it is whole or absent.
// Returns the files written, by track id; throws std::runtime_error naming the file that could
// not be written (those before it stay written), std::invalid_argument for fps <= 0.
std::vector<BvhTrackFile> write_track_bvhs(const std::string &pattern, const LocomotionModel &model,
                                           double fps, const std::vector<DecodedFrame> &frames);

} // namespace locomotion
