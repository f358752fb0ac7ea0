// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/model.hpp"

#include <nlohmann/json.hpp>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace locomotion
{

const char *const kCmuAttribution =
    "The data used in this project was obtained from mocap.cs.cmu.edu. The database was "
    "created with funding from NSF EIA-0196217.";

namespace
{

using json = nlohmann::json;
using Quats = std::array<Eigen::Quaterniond, kJointCount>;

// Rest direction of the bone from a joint's parent to it, for parents with a single canonical
// child (the pose the model's BVH export stands in: legs and arms down, feet forward).
Eigen::Vector3d rest_direction(Joint child)
{
  switch (child) {
  case Joint::Neck:
    return Eigen::Vector3d::UnitZ();
  case Joint::LToe:
  case Joint::RToe:
    return Eigen::Vector3d::UnitX();
  default:
    return -Eigen::Vector3d::UnitZ();
  }
}

// The single canonical child of a joint, Joint::Count for leaves, or Hips/Neck's marker.
Joint only_child(Joint j)
{
  switch (j) {
  case Joint::Spine:
    return Joint::Neck;
  case Joint::LShoulder:
    return Joint::LElbow;
  case Joint::LElbow:
    return Joint::LWrist;
  case Joint::RShoulder:
    return Joint::RElbow;
  case Joint::RElbow:
    return Joint::RWrist;
  case Joint::LHip:
    return Joint::LKnee;
  case Joint::LKnee:
    return Joint::LAnkle;
  case Joint::LAnkle:
    return Joint::LToe;
  case Joint::RHip:
    return Joint::RKnee;
  case Joint::RKnee:
    return Joint::RAnkle;
  case Joint::RAnkle:
    return Joint::RToe;
  default:
    return Joint::Count;
  }
}

// Frame whose y axis is the left-right direction and z the up direction made orthogonal to it.
Eigen::Quaterniond frame_from(const Eigen::Vector3d &left, const Eigen::Vector3d &up)
{
  Eigen::Vector3d y = left.normalized();
  Eigen::Vector3d z = (up - up.dot(y) * y).normalized();
  Eigen::Matrix3d r;
  r.col(0) = y.cross(z);
  r.col(1) = y;
  r.col(2) = z;
  return Eigen::Quaterniond(r).normalized();
}

Stat stat_of(const std::vector<double> &v)
{
  Stat s;
  if (v.empty())
    return s;
  for (double x : v)
    s.mean += x;
  s.mean /= double(v.size());
  for (double x : v)
    s.std += (x - s.mean) * (x - s.mean);
  s.std = v.size() > 1 ? std::sqrt(s.std / double(v.size() - 1)) : 0.0;
  return s;
}

// Values are stored to 1e-6 (µm, µrad): far below mocap accuracy, and keeps the file compact.
double rounded(double v)
{
  return std::round(v * 1e6) / 1e6;
}

json stat_json(const Stat &s)
{
  return {{"mean", rounded(s.mean)}, {"std", rounded(s.std)}};
}

const char *mode_key(Mode m)
{
  return mode_name(m);
}

// Reading with errors that name the file and the key path.
struct Reader {
  std::string source;

  const json &at(const json &j, const std::string &key, const std::string &where) const
  {
    if (!j.is_object())
      fail(where + " is not a JSON object");
    auto it = j.find(key);
    if (it == j.end())
      fail("missing key '" + where + "." + key + "'");
    return *it;
  }
  double number(const json &j, const std::string &where) const
  {
    if (!j.is_number())
      fail("'" + where + "' must be a number");
    double v = j.get<double>();
    if (!std::isfinite(v))
      fail("'" + where + "' is not finite");
    return v;
  }
  const json &array(const json &j, size_t size, const std::string &where) const
  {
    if (!j.is_array() || j.size() != size)
      fail("'" + where + "' must be an array of " + std::to_string(size) + " values");
    return j;
  }
  [[noreturn]] void fail(const std::string &msg) const
  {
    throw std::runtime_error(source + ": " + msg +
                             " (rebuild the model with locomotion-model build)");
  }
};

} // namespace

std::array<Eigen::Quaterniond, kJointCount> joint_frames(const Pose &p)
{
  Quats g;
  for (int i = 0; i < kJointCount; ++i) {
    Joint j = Joint(i);
    if (j == Joint::Hips) {
      g[size_t(i)] = frame_from(p[Joint::LHip] - p[Joint::RHip], p[Joint::Spine] - p[Joint::Hips]);
      continue;
    }
    if (j == Joint::Neck) {
      g[size_t(i)] =
          frame_from(p[Joint::LShoulder] - p[Joint::RShoulder], p[Joint::Head] - p[Joint::Neck]);
      continue;
    }
    const Eigen::Quaterniond &parent = g[size_t(joint_parent(j))];
    Joint c = only_child(j);
    if (c == Joint::Count) {
      g[size_t(i)] = parent;
      continue;
    }
    Eigen::Vector3d from = parent * rest_direction(c);
    Eigen::Vector3d to = p[c] - p[j];
    g[size_t(i)] = (Eigen::Quaterniond::FromTwoVectors(from, to) * parent).normalized();
  }
  return g;
}

JointRotations local_rotations(const std::array<Eigen::Quaterniond, kJointCount> &frames)
{
  JointRotations r;
  r[0] = frames[0];
  for (int i = 1; i < kJointCount; ++i)
    r[size_t(i)] =
        (frames[size_t(joint_parent(Joint(i)))].conjugate() * frames[size_t(i)]).normalized();
  return r;
}

Eigen::Quaterniond average_rotation(const std::vector<Eigen::Quaterniond> &qs)
{
  if (qs.empty())
    throw std::invalid_argument("average_rotation: no rotations to average");
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  for (const auto &q : qs)
    m += q.coeffs() * q.coeffs().transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(m);
  Eigen::Vector4d v = es.eigenvectors().col(3); // largest eigenvalue last
  Eigen::Quaterniond q(v[3], v[0], v[1], v[2]); // coeffs() order is x, y, z, w
  // Fix the sign to the hemisphere of the inputs, so stored curves have no sign flips.
  if (q.coeffs().dot(qs.front().coeffs()) < 0)
    q.coeffs() = -q.coeffs();
  return q.normalized();
}

const LocomotionModel::ModeStats &LocomotionModel::stats(Mode m) const
{
  if (int(m) < 0 || int(m) > 2)
    throw std::invalid_argument("LocomotionModel: invalid Mode " + std::to_string(int(m)));
  return stats_[size_t(m)];
}

const LocomotionModel::ModeCurve &LocomotionModel::curve(Mode m) const
{
  if (int(m) < 0 || int(m) > 2)
    throw std::invalid_argument("LocomotionModel: invalid Mode " + std::to_string(int(m)));
  return curves_[size_t(m)];
}

LocomotionModel LocomotionModel::build(const std::vector<ModelSource> &sources,
                                       const std::string &attribution, int samples_per_cycle,
                                       const CycleParams &params_in)
{
  if (samples_per_cycle < 16 || samples_per_cycle % 16 != 0)
    throw std::invalid_argument("samples_per_cycle must be a positive multiple of 16 (phases), "
                                "got " +
                                std::to_string(samples_per_cycle));
  CycleParams params = params_in;
  params.samples = samples_per_cycle;
  LocomotionModel model;
  model.samples_ = samples_per_cycle;
  model.attribution_ = attribution;

  // Per mode: per sample, per joint, the rotations to average; plus root heights.
  std::array<std::vector<std::array<std::vector<Eigen::Quaterniond>, kJointCount>>, 3> rots;
  std::array<std::vector<std::vector<double>>, 3> roots;
  for (Mode m : {Mode::Walk, Mode::Run, Mode::Stand}) {
    size_t n = m == Mode::Stand ? 1 : size_t(samples_per_cycle);
    rots[size_t(m)].resize(n);
    roots[size_t(m)].resize(n);
  }
  std::array<std::vector<double>, 3> durations, strides, speeds;
  std::array<Eigen::Vector3d, kJointCount> offset_sum;
  offset_sum.fill(Eigen::Vector3d::Zero());
  double offset_count = 0, stature_sum = 0;

  auto add_pose = [&](Mode m, size_t sample, const Pose &body, double stature) {
    Quats g = joint_frames(body);
    JointRotations local = local_rotations(g);
    for (int j = 0; j < kJointCount; ++j)
      rots[size_t(m)][sample][size_t(j)].push_back(local[size_t(j)]);
    roots[size_t(m)][sample].push_back(body[Joint::Hips].z() / stature);
    for (int j = 1; j < kJointCount; ++j) {
      Joint p = joint_parent(Joint(j));
      offset_sum[size_t(j)] +=
          g[size_t(p)].conjugate() * (body.joints[size_t(j)] - body[p]) / stature;
    }
    offset_count += 1;
  };

  for (const auto &src : sources) {
    BvhClip clip = read_bvh(src.path);
    BodyTrack track = body_track(clip, params);
    std::string name = src.path.substr(src.path.find_last_of('/') + 1);
    model.sources_.push_back(std::string(mode_name(src.mode)) + ":" + name);
    stature_sum += track.stature_m;
    if (src.mode == Mode::Stand) {
      for (size_t i = 0; i < track.world.size(); ++i) {
        const Pose &w = track.world[i];
        Pose body = to_body_frame(w, Eigen::Vector2d(w[Joint::Hips].x(), w[Joint::Hips].y()),
                                  pelvis_facing(w), track.floor_z);
        add_pose(Mode::Stand, 0, body, track.stature_m);
        speeds[size_t(Mode::Stand)].push_back(track.speed[i]);
      }
      continue;
    }
    std::vector<Cycle> cycles = extract_cycles(clip, params);
    for (const Cycle &c : cycles) {
      durations[size_t(src.mode)].push_back(c.duration);
      strides[size_t(src.mode)].push_back(c.stride_length);
      speeds[size_t(src.mode)].push_back(c.speed);
      for (size_t s = 0; s < c.poses.size(); ++s)
        add_pose(src.mode, s, c.poses[s], track.stature_m);
    }
  }
  for (Mode m : {Mode::Walk, Mode::Run, Mode::Stand})
    if (rots[size_t(m)][0][0].empty())
      throw std::runtime_error(std::string("LocomotionModel::build: no usable ") + mode_name(m) +
                               " data: give at least one " + mode_name(m) +
                               " clip (with complete cycles for walk and run)");

  model.height_m_ = stature_sum / double(sources.size());
  for (int j = 0; j < kJointCount; ++j)
    model.offsets_[size_t(j)] = offset_sum[size_t(j)] / offset_count;
  for (Mode m : {Mode::Walk, Mode::Run, Mode::Stand}) {
    ModeStats &st = model.stats_[size_t(m)];
    st.duration = stat_of(durations[size_t(m)]);
    st.stride = stat_of(strides[size_t(m)]);
    st.speed = stat_of(speeds[size_t(m)]);
    st.count = int(m == Mode::Stand ? speeds[size_t(m)].size() : durations[size_t(m)].size());
    ModeCurve &cv = model.curves_[size_t(m)];
    for (size_t s = 0; s < rots[size_t(m)].size(); ++s) {
      JointRotations r;
      for (int j = 0; j < kJointCount; ++j)
        r[size_t(j)] = average_rotation(rots[size_t(m)][s][size_t(j)]);
      cv.samples.push_back(r);
      cv.root_height.push_back(stat_of(roots[size_t(m)][s]).mean);
    }
  }
  return model;
}

std::string LocomotionModel::to_json() const
{
  json j;
  j["format"] = "gst-locomotion model";
  j["version"] = kVersion;
  j["attribution"] = attribution_;
  j["source"] = sources_;
  j["height_m"] = rounded(height_m_);
  j["samples_per_cycle"] = samples_;
  json joints = json::array(), parents = json::array(), offsets = json::array();
  for (int i = 0; i < kJointCount; ++i) {
    joints.push_back(joint_name(Joint(i)));
    Joint p = joint_parent(Joint(i));
    parents.push_back(p == Joint::Count ? json(nullptr) : json(joint_name(p)));
    const auto &o = offsets_[size_t(i)];
    offsets.push_back({rounded(o.x()), rounded(o.y()), rounded(o.z())});
  }
  j["skeleton"] = {{"joints", joints},
                   {"parents", parents},
                   {"offsets", offsets},
                   {"note", "offsets in the parent's frame, in units of height_m"}};
  json modes;
  for (Mode m : {Mode::Walk, Mode::Run, Mode::Stand}) {
    const ModeStats &st = stats_[size_t(m)];
    const ModeCurve &cv = curves_[size_t(m)];
    json mj;
    mj["count"] = st.count;
    mj["cycle_duration"] = stat_json(st.duration);
    mj["stride_length"] = stat_json(st.stride);
    mj["speed"] = stat_json(st.speed);
    json roots = json::array(), rots = json::array();
    for (size_t s = 0; s < cv.samples.size(); ++s) {
      roots.push_back(rounded(cv.root_height[s]));
      json flat = json::array();
      for (const auto &q : cv.samples[s])
        for (double v : {q.w(), q.x(), q.y(), q.z()})
          flat.push_back(rounded(v));
      rots.push_back(flat);
    }
    mj["root_height"] = roots;
    mj["rotations"] = rots;
    modes[mode_key(m)] = mj;
  }
  j["modes"] = modes;
  j["note"] = "rotations: per sample, w x y z of each joint's local rotation in skeleton order";
  return j.dump();
}

void LocomotionModel::save(const std::string &path) const
{
  std::ofstream out(path, std::ios::binary);
  if (!out)
    throw std::runtime_error("cannot write model file '" + path + "'");
  out << to_json() << "\n";
  if (!out)
    throw std::runtime_error("error while writing model file '" + path + "'");
}

LocomotionModel LocomotionModel::load(const std::string &path)
{
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw std::runtime_error("cannot open model file '" + path + "'");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse(ss.str(), path);
}

LocomotionModel LocomotionModel::parse(const std::string &text, const std::string &source)
{
  Reader rd{source};
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception &e) { // parse_error, and out_of_range for a number like 1e999
    rd.fail(std::string("not valid JSON: ") + e.what());
  }
  const json &version = rd.at(j, "version", "model");
  if (!version.is_number_integer() || version.get<int>() != kVersion)
    rd.fail("unsupported model version " + version.dump() + " (this program reads version " +
            std::to_string(kVersion) + ")");
  LocomotionModel m;
  const json &attr = rd.at(j, "attribution", "model");
  if (!attr.is_string())
    rd.fail("'attribution' must be a string");
  m.attribution_ = attr.get<std::string>();
  const json &src = rd.at(j, "source", "model");
  if (!src.is_array())
    rd.fail("'source' must be an array of clip names");
  for (const auto &s : src) {
    if (!s.is_string())
      rd.fail("'source' entries must be strings");
    m.sources_.push_back(s.get<std::string>());
  }
  m.height_m_ = rd.number(rd.at(j, "height_m", "model"), "height_m");
  if (!(m.height_m_ > 0.5 && m.height_m_ < 3.0))
    rd.fail("'height_m' must be a human stature in metres");
  const json &samples = rd.at(j, "samples_per_cycle", "model");
  if (!samples.is_number_integer() || samples.get<int>() < 16 || samples.get<int>() % 16 != 0)
    rd.fail("'samples_per_cycle' must be a positive multiple of 16");
  m.samples_ = samples.get<int>();

  const json &skel = rd.at(j, "skeleton", "model");
  const json &names = rd.array(rd.at(skel, "joints", "skeleton"), kJointCount, "skeleton.joints");
  const json &offs = rd.array(rd.at(skel, "offsets", "skeleton"), kJointCount, "skeleton.offsets");
  for (int i = 0; i < kJointCount; ++i) {
    if (names[size_t(i)] != joint_name(Joint(i)))
      rd.fail("skeleton.joints[" + std::to_string(i) + "] is " + names[size_t(i)].dump() +
              ", expected \"" + joint_name(Joint(i)) + "\"");
    std::string where = "skeleton.offsets[" + std::to_string(i) + "]";
    const json &o = rd.array(offs[size_t(i)], 3, where);
    for (int k = 0; k < 3; ++k)
      m.offsets_[size_t(i)][k] = rd.number(o[size_t(k)], where);
  }

  const json &modes = rd.at(j, "modes", "model");
  for (Mode mode : {Mode::Walk, Mode::Run, Mode::Stand}) {
    std::string w = std::string("modes.") + mode_key(mode);
    const json &mj = rd.at(modes, mode_key(mode), "modes");
    ModeStats &st = m.stats_[size_t(mode)];
    auto read_stat = [&](const char *key) {
      const json &s = rd.at(mj, key, w);
      return Stat{rd.number(rd.at(s, "mean", w + "." + key), w + "." + key + ".mean"),
                  rd.number(rd.at(s, "std", w + "." + key), w + "." + key + ".std")};
    };
    st.duration = read_stat("cycle_duration");
    st.stride = read_stat("stride_length");
    st.speed = read_stat("speed");
    const json &count = rd.at(mj, "count", w);
    if (!count.is_number_integer() || count.get<int>() < 1)
      rd.fail("'" + w + ".count' must be a positive integer");
    st.count = count.get<int>();
    if (mode != Mode::Stand && !(st.duration.mean > 0.1 && st.duration.mean < 5.0))
      rd.fail("'" + w + ".cycle_duration.mean' must be a cycle duration in seconds");
    size_t n = mode == Mode::Stand ? 1 : size_t(m.samples_);
    const json &roots = rd.array(rd.at(mj, "root_height", w), n, w + ".root_height");
    const json &rots = rd.array(rd.at(mj, "rotations", w), n, w + ".rotations");
    ModeCurve &cv = m.curves_[size_t(mode)];
    for (size_t s = 0; s < n; ++s) {
      std::string ws = w + ".rotations[" + std::to_string(s) + "]";
      cv.root_height.push_back(rd.number(roots[s], w + ".root_height"));
      const json &flat = rd.array(rots[s], 4 * kJointCount, ws);
      JointRotations r;
      for (int k = 0; k < kJointCount; ++k) {
        Eigen::Quaterniond q(
            rd.number(flat[size_t(4 * k)], ws), rd.number(flat[size_t(4 * k + 1)], ws),
            rd.number(flat[size_t(4 * k + 2)], ws), rd.number(flat[size_t(4 * k + 3)], ws));
        if (std::abs(q.norm() - 1.0) > 1e-3)
          rd.fail("'" + ws + "' holds a quaternion of norm " + std::to_string(q.norm()) +
                  " for joint " + joint_name(Joint(k)) + " (must be a unit quaternion)");
        r[size_t(k)] = q.normalized();
      }
      cv.samples.push_back(r);
    }
  }
  return m;
}

JointRotations LocomotionModel::rotations(Mode m, double phi) const
{
  const ModeCurve &cv = curve(m);
  if (cv.samples.empty())
    throw std::logic_error("LocomotionModel: empty model (build or load it first)");
  if (m == Mode::Stand)
    return cv.samples[0];
  if (!std::isfinite(phi))
    throw std::invalid_argument("LocomotionModel: phase must be finite");
  double wrapped = phi - std::floor(phi);
  double x = wrapped * double(cv.samples.size());
  size_t i = std::min(size_t(x), cv.samples.size() - 1);
  double w = x - double(i);
  const JointRotations &a = cv.samples[i];
  const JointRotations &b = cv.samples[(i + 1) % cv.samples.size()];
  JointRotations r;
  for (int j = 0; j < kJointCount; ++j)
    r[size_t(j)] = a[size_t(j)].slerp(w, b[size_t(j)]);
  return r;
}

double LocomotionModel::root_height(Mode m, double phi, double height_m) const
{
  const ModeCurve &cv = curve(m);
  if (cv.root_height.empty())
    throw std::logic_error("LocomotionModel: empty model (build or load it first)");
  if (m == Mode::Stand)
    return cv.root_height[0] * height_m;
  if (!std::isfinite(phi))
    throw std::invalid_argument("LocomotionModel: phase must be finite");
  double x = (phi - std::floor(phi)) * double(cv.root_height.size());
  size_t i = std::min(size_t(x), cv.root_height.size() - 1);
  double w = x - double(i);
  double a = cv.root_height[i], b = cv.root_height[(i + 1) % cv.root_height.size()];
  return ((1 - w) * a + w * b) * height_m;
}

Eigen::Vector3d LocomotionModel::offset(Joint j, double height_m) const
{
  if (int(j) < 0 || int(j) >= kJointCount)
    throw std::invalid_argument("LocomotionModel::offset: invalid joint");
  return offsets_[size_t(j)] * height_m;
}

Pose LocomotionModel::forward_kinematics(const JointRotations &rot, double root_height_m,
                                         double height_m) const
{
  Quats g;
  Pose p;
  p[Joint::Hips] = Eigen::Vector3d(0, 0, root_height_m);
  g[0] = rot[0];
  for (int i = 1; i < kJointCount; ++i) {
    size_t parent = size_t(joint_parent(Joint(i)));
    g[size_t(i)] = g[parent] * rot[size_t(i)];
    p.joints[size_t(i)] = p.joints[parent] + g[parent] * (offsets_[size_t(i)] * height_m);
  }
  return p;
}

Pose LocomotionModel::pose(Mode m, double phi, double height_m) const
{
  if (!(height_m > 0) || !std::isfinite(height_m))
    throw std::invalid_argument("LocomotionModel::pose: height must be positive metres");
  return forward_kinematics(rotations(m, phi), root_height(m, phi, height_m), height_m);
}

Pose LocomotionModel::phase_pose(Mode m, int phase, double height_m) const
{
  if (phase < 0 || phase >= kPhases)
    throw std::invalid_argument("LocomotionModel::phase_pose: phase " + std::to_string(phase) +
                                " outside 0.." + std::to_string(kPhases - 1));
  return pose(m, double(phase) / kPhases, height_m);
}

} // namespace locomotion
