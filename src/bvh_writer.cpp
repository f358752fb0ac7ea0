// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/bvh_writer.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iomanip>
#include <locale>
#include <map>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace locomotion
{

namespace
{

// CMU names, which map_joints (src/skeleton.cpp) and most animation tools recognise.
const char *bvh_joint_name(Joint j)
{
  static const char *names[] = {
      "Hips",     "Spine",       "Neck",         "Head",      "LeftArm",   "LeftForeArm",
      "LeftHand", "RightArm",    "RightForeArm", "RightHand", "LeftUpLeg", "LeftLeg",
      "LeftFoot", "LeftToeBase", "RightUpLeg",   "RightLeg",  "RightFoot", "RightToeBase"};
  return names[int(j)];
}

// Length of the End Site beyond a leaf joint, as a fraction of stature (Drillis & Contini's
// segment proportions: chin to crown 0.130, hand 0.108; toes about a third of the 0.152 foot).
double end_site_fraction(Joint j)
{
  switch (j) {
  case Joint::Head:
    return 0.130;
  case Joint::LWrist:
  case Joint::RWrist:
    return 0.108;
  default:
    return 0.05;
  }
}

std::array<std::vector<Joint>, kJointCount> canonical_children()
{
  std::array<std::vector<Joint>, kJointCount> children;
  for (int j = 1; j < kJointCount; ++j)
    children[size_t(joint_parent(Joint(j)))].push_back(Joint(j));
  return children;
}

// Three numbers in the C locale's notation: printf would follow the process's LC_NUMERIC (an
// application may set a locale with decimal commas), which no BVH reader accepts.
std::string vec3(const Eigen::Vector3d &v)
{
  std::ostringstream out;
  out.imbue(std::locale::classic());
  out << std::fixed << std::setprecision(6) << v.x() << ' ' << v.y() << ' ' << v.z();
  return out.str();
}

// Writes the hierarchy below joint j depth-first; order receives the joints in channel order.
void write_joint(std::ostringstream &out, const LocomotionModel &model, double height_m, Joint j,
                 int depth, const std::array<std::vector<Joint>, kJointCount> &children,
                 std::vector<Joint> &order)
{
  const Eigen::Quaterniond c = bvh_from_world();
  const std::string pad(size_t(depth) * 2, ' ');
  order.push_back(j);
  if (j == Joint::Hips) {
    out << "ROOT Hips\n{\n  OFFSET 0.000000 0.000000 0.000000\n"
        << "  CHANNELS 6 Xposition Yposition Zposition Yrotation Xrotation Zrotation\n";
  } else {
    out << pad << "JOINT " << bvh_joint_name(j) << "\n"
        << pad << "{\n"
        << pad << "  OFFSET " << vec3(c * model.offset(j, height_m)) << "\n"
        << pad << "  CHANNELS 3 Zrotation Yrotation Xrotation\n";
  }
  const auto &kids = children[size_t(j)];
  for (Joint k : kids)
    write_joint(out, model, height_m, k, depth + 1, children, order);
  if (kids.empty()) {
    // Leaves carry identity rotations in the model, so the End Site continues the last bone.
    const Eigen::Vector3d bone = model.offset(j, height_m);
    const Eigen::Vector3d end = bone.normalized() * end_site_fraction(j) * height_m;
    out << pad << "  End Site\n"
        << pad << "  {\n"
        << pad << "    OFFSET " << vec3(c * end) << "\n"
        << pad << "  }\n";
  }
  out << pad << "}\n";
}

// Euler axes (file axes: 0 X left, 1 Y up, 2 Z forward) in channel order. The middle axis is
// the one whose angle must stay away from ±90° (gimbal lock): for the root, pitch, so the heading
// (about Y) is free; for the joints, Y, the twist about hanging limbs, so that flexion (about X)
// may pass 90° at the knees and elbows.
constexpr int kRootAxes[3] = {1, 0, 2};
constexpr int kJointAxes[3] = {2, 1, 0};

// Euler angles (radians) of r = R(axes[0], a) R(axes[1], b) R(axes[2], c), chosen among the two
// solutions and their 2π turns to be closest to previous: Eigen's eulerAngles keeps its first
// angle in [0, π], which would make the curves jump by half turns between frames.
Eigen::Vector3d continuous_euler(const Eigen::Quaterniond &r, const int (&axes)[3],
                                 const Eigen::Vector3d &previous)
{
  const Eigen::Vector3d e = r.toRotationMatrix().eulerAngles(axes[0], axes[1], axes[2]);
  const Eigen::Vector3d alternatives[2] = {e,
                                           Eigen::Vector3d(e[0] + M_PI, M_PI - e[1], e[2] + M_PI)};
  Eigen::Vector3d best = e;
  double best_dist = INFINITY;
  for (Eigen::Vector3d a : alternatives) {
    for (int k = 0; k < 3; ++k)
      a[k] -= 2 * M_PI * std::round((a[k] - previous[k]) / (2 * M_PI));
    const double d = (a - previous).squaredNorm();
    if (d < best_dist) {
      best_dist = d;
      best = a;
    }
  }
  return best;
}

void check_input(const LocomotionModel &model, double height_m, double frame_time_s,
                 const std::vector<BvhTrackFrame> &frames)
{
  if (frames.empty())
    throw std::invalid_argument("bvh_text: no frames to write (a track needs at least one frame)");
  if (!(frame_time_s > 0) || !std::isfinite(frame_time_s))
    throw std::invalid_argument("bvh_text: frame time " + std::to_string(frame_time_s) +
                                " s must be a positive number of seconds (1 / fps)");
  if (!(height_m > 0) || !std::isfinite(height_m))
    throw std::invalid_argument("bvh_text: height " + std::to_string(height_m) +
                                " m must be a positive stature in metres");
  if (model.samples_per_cycle() == 0)
    throw std::invalid_argument("bvh_text: empty model (load or build it first)");
  for (size_t i = 0; i < frames.size(); ++i) {
    const BvhTrackFrame &f = frames[i];
    if (int(f.mode) < 0 || int(f.mode) > 2)
      throw std::invalid_argument("bvh_text: frame " + std::to_string(i) + " has invalid mode " +
                                  std::to_string(int(f.mode)));
    if (!std::isfinite(f.phi) || !f.ground.allFinite() || !std::isfinite(f.heading))
      throw std::invalid_argument("bvh_text: frame " + std::to_string(i) +
                                  " has a non-finite phase, ground position or heading");
  }
}

} // namespace

Eigen::Quaterniond bvh_from_world()
{
  Eigen::Matrix3d m;
  m << 0, 1, 0, // file X = world Y (the person's left at heading 0)
      0, 0, 1,  // file Y = world Z (up)
      1, 0, 0;  // file Z = world X (forward at heading 0)
  return Eigen::Quaterniond(m);
}

std::string bvh_text(const LocomotionModel &model, double height_m, double frame_time_s,
                     const std::vector<BvhTrackFrame> &frames)
{
  check_input(model, height_m, frame_time_s, frames);
  const auto children = canonical_children();
  std::vector<Joint> order;
  std::ostringstream out;
  out.imbue(std::locale::classic()); // no digit grouping in "Frames:", whatever the global locale
  out << "HIERARCHY\n";
  write_joint(out, model, height_m, Joint::Hips, 0, children, order);

  out << "MOTION\nFrames: " << frames.size() << "\nFrame Time: " << std::fixed
      << std::setprecision(9) << frame_time_s << "\n";

  const Eigen::Quaterniond c = bvh_from_world();
  std::vector<Eigen::Vector3d> previous(order.size(), Eigen::Vector3d::Zero());
  for (const BvhTrackFrame &f : frames) {
    const JointRotations rot = model.rotations(f.mode, f.phi);
    const Eigen::Quaterniond turn(Eigen::AngleAxisd(f.heading, Eigen::Vector3d::UnitZ()));
    const Eigen::Vector3d root(f.ground.x(), f.ground.y(),
                               model.root_height(f.mode, f.phi, height_m));
    out << vec3(c * root);
    for (size_t k = 0; k < order.size(); ++k) {
      const Joint j = order[k];
      // A world-frame rotation R acts on file coordinates as C R C⁻¹.
      const Eigen::Quaterniond world = j == Joint::Hips ? turn * rot[0] : rot[size_t(j)];
      const Eigen::Quaterniond file = (c * world * c.conjugate()).normalized();
      previous[k] = continuous_euler(file, j == Joint::Hips ? kRootAxes : kJointAxes, previous[k]);
      const Eigen::Vector3d deg = previous[k] * (180.0 / M_PI);
      out << ' ' << vec3(deg);
    }
    out << '\n';
  }
  return out.str();
}

void write_bvh(const std::string &path, const LocomotionModel &model, double height_m,
               double frame_time_s, const std::vector<BvhTrackFrame> &frames)
{
  const std::string text = bvh_text(model, height_m, frame_time_s, frames);
  // Written under a temporary name in the same folder, then renamed over the final one (atomic
  // on one file system): a process killed while writing leaves no half-written file under the
  // final name. The name is unique per process and call, so that writers never share one.
  static std::atomic<unsigned> serial{0};
  const std::string tmp =
      path + ".partial-" + std::to_string(::getpid()) + "-" + std::to_string(serial.fetch_add(1));
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0)
    throw std::runtime_error("cannot write BVH file '" + path + "' (" + std::strerror(errno) +
                             "; does the folder exist and is it writable?)");
  const auto fail = [&](const char *what) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw std::runtime_error("error while writing BVH file '" + path + "': " + what + " (" +
                             std::strerror(err) + "; disk full?)");
  };
  for (size_t done = 0; done < text.size();) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR)
      continue;
    if (n <= 0) {
      const int err = errno;
      ::close(fd);
      errno = err;
      fail("write");
    }
    done += size_t(n);
  }
  if (::close(fd) != 0)
    fail("close");
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    fail("rename");
}

std::string bvh_track_path(const std::string &pattern, int id)
{
  const std::string n = std::to_string(id);
  const size_t at = pattern.find("%u");
  if (at != std::string::npos)
    return pattern.substr(0, at) + n + pattern.substr(at + 2);
  const size_t dot = pattern.rfind('.');
  const size_t slash = pattern.rfind('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash))
    return pattern + "-" + n;
  return pattern.substr(0, dot) + "-" + n + pattern.substr(dot);
}

std::vector<BvhTrackFile> write_track_bvhs(const std::string &pattern, const LocomotionModel &model,
                                           double fps, const std::vector<DecodedFrame> &frames)
{
  if (!(fps > 0))
    throw std::invalid_argument("write_track_bvhs: the frame rate must be positive, not " +
                                std::to_string(fps));
  std::map<int, std::vector<BvhTrackFrame>> motion;
  std::map<int, std::vector<double>> heights;
  for (const DecodedFrame &d : frames)
    for (const DecodedTrack &t : d.tracks) {
      motion[t.track.id].push_back({t.mode, t.phi, t.track.ground, t.track.heading});
      heights[t.track.id].push_back(t.track.height);
    }
  std::vector<BvhTrackFile> written;
  for (const auto &[id, m] : motion) {
    std::vector<double> &h = heights[id];
    std::nth_element(h.begin(), h.begin() + h.size() / 2, h.end());
    const std::string path = bvh_track_path(pattern, id);
    write_bvh(path, model, std::clamp(h[h.size() / 2], 1.0, 2.3), 1.0 / fps, m);
    written.push_back({id, path, m.size()});
  }
  return written;
}

} // namespace locomotion
