// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/cycles.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace locomotion
{

namespace
{

Eigen::Vector2d horizontal(const Eigen::Vector3d &v)
{
  return {v.x(), v.y()};
}

// Value of a per-frame series at time t by linear interpolation.
template <typename T> T interpolate(const std::vector<T> &v, double frame_time, double t)
{
  double x = std::clamp(t / frame_time, 0.0, double(v.size() - 1));
  size_t i = std::min(size_t(x), v.size() - 1);
  double w = x - double(i);
  if (i + 1 >= v.size())
    return v[i];
  return v[i] * (1.0 - w) + v[i + 1] * w;
}

// Time of the zero crossing of the phase signal between frames i-1 and i.
double crossing_time(const BodyTrack &track, size_t i)
{
  double a = track.phase_signal[i - 1], b = track.phase_signal[i];
  double w = (a == b) ? 0.0 : a / (a - b);
  return track.time[i - 1] + std::clamp(w, 0.0, 1.0) * (track.time[i] - track.time[i - 1]);
}

} // namespace

Eigen::Vector2d pelvis_facing(const Pose &p)
{
  // forward = left × up, so (x forward, y left, z up) is right-handed.
  Eigen::Vector3d left = p[Joint::LHip] - p[Joint::RHip];
  Eigen::Vector2d f(left.y(), -left.x());
  if (f.norm() < 1e-9)
    return {1.0, 0.0};
  return f.normalized();
}

Pose to_body_frame(const Pose &world, const Eigen::Vector2d &origin, const Eigen::Vector2d &heading,
                   double floor_z)
{
  Eigen::Vector2d x = heading.normalized();
  Eigen::Vector2d y(-x.y(), x.x());
  Pose out;
  for (int j = 0; j < kJointCount; ++j) {
    const Eigen::Vector3d &p = world.joints[size_t(j)];
    Eigen::Vector2d d = horizontal(p) - origin;
    out.joints[size_t(j)] = Eigen::Vector3d(d.dot(x), d.dot(y), p.z() - floor_z);
  }
  return out;
}

BodyTrack body_track(const BvhClip &clip, const CycleParams &params)
{
  if (clip.frame_count() < 2)
    throw std::runtime_error(clip.source + ": a clip needs at least 2 frames to track motion");
  JointMap map = map_joints(clip);
  BodyTrack tr;
  tr.stature_m = stature(clip, map);
  const size_t n = size_t(clip.frame_count());
  std::vector<double> lowest_foot;
  for (size_t i = 0; i < n; ++i) {
    tr.time.push_back(double(i) * clip.frame_time);
    tr.world.push_back(canonical_pose(map, world_positions(clip, int(i))));
    const Pose &p = tr.world.back();
    tr.ground.push_back(horizontal(p[Joint::Hips]));
    lowest_foot.push_back(std::min(
        {p[Joint::LAnkle].z(), p[Joint::RAnkle].z(), p[Joint::LToe].z(), p[Joint::RToe].z()}));
  }
  std::nth_element(lowest_foot.begin(), lowest_foot.begin() + long(n / 20), lowest_foot.end());
  tr.floor_z = lowest_foot[n / 20] - params.foot_joint_clearance_m;

  // Centred difference over the window = the mean velocity over it (a box-filter smoothing).
  long half = std::max(1L, std::lround(params.heading_window_s / clip.frame_time / 2));
  std::vector<Eigen::Vector2d> velocity(n);
  for (size_t i = 0; i < n; ++i) {
    size_t a = size_t(std::max(0L, long(i) - half));
    size_t b = size_t(std::min(long(n) - 1, long(i) + half));
    velocity[i] = (tr.ground[b] - tr.ground[a]) / (tr.time[b] - tr.time[a]);
    tr.speed.push_back(velocity[i].norm());
  }
  // Heading: direction of motion; kept while nearly still; before the first motion, the first
  // moving heading; for a clip that never moves, the pelvis facing.
  tr.heading.assign(n, Eigen::Vector2d::Zero());
  bool have = false;
  Eigen::Vector2d last;
  for (size_t i = 0; i < n; ++i) {
    if (tr.speed[i] >= params.heading_min_speed) {
      last = velocity[i].normalized();
      have = true;
    }
    if (have)
      tr.heading[i] = last;
  }
  if (!have) {
    for (size_t i = 0; i < n; ++i)
      tr.heading[i] = pelvis_facing(tr.world[i]);
  } else {
    size_t first = 0;
    while (tr.heading[first].isZero())
      ++first;
    for (size_t i = 0; i < first; ++i)
      tr.heading[i] = tr.heading[first];
  }
  for (size_t i = 0; i < n; ++i) {
    const Pose &p = tr.world[i];
    tr.phase_signal.push_back(horizontal(p[Joint::RAnkle] - p[Joint::LAnkle]).dot(tr.heading[i]));
  }
  return tr;
}

std::vector<Cycle> extract_cycles(const BvhClip &clip, const CycleParams &params)
{
  if (params.samples < 2)
    throw std::invalid_argument("CycleParams::samples must be at least 2");
  BodyTrack tr = body_track(clip, params);
  const JointMap map = map_joints(clip);
  const size_t n = tr.time.size();
  const double h = params.crossing_hysteresis_m;

  // Leg crossings with hysteresis: the signal goes from clearly negative to clearly positive
  // (the phase origin, φ = 0: right ankle passes the left going forward) or the other way
  // (φ = 1/2); the crossing is the last zero crossing before the signal became clear.
  struct Crossing {
    double time;
    bool origin;
  };
  std::vector<Crossing> crossings;
  int state = 0; // -1 clearly negative, +1 clearly positive, 0 not yet known
  size_t last_zero = 0;
  for (size_t i = 1; i < n; ++i) {
    if ((tr.phase_signal[i - 1] < 0) != (tr.phase_signal[i] < 0))
      last_zero = i;
    int now = tr.phase_signal[i] > h ? 1 : tr.phase_signal[i] < -h ? -1 : state;
    if (now != state && state != 0 && last_zero > 0)
      crossings.push_back({crossing_time(tr, last_zero), now == 1});
    state = now;
  }

  // Clips are short (often under two cycles), so cycles run from a crossing to the next one of
  // the same kind: origin to origin, or φ = 1/2 to φ = 1/2 with the origin inside. Time is
  // normalised piecewise-linearly between the three crossings (landmark registration), so both
  // leg crossings land on the same phase in every cycle.
  std::vector<Cycle> cycles;
  for (size_t k = 0; k + 2 < crossings.size(); ++k) {
    Cycle c;
    const Crossing &a = crossings[k], &m = crossings[k + 1], &b = crossings[k + 2];
    c.start_time = a.time;
    c.end_time = b.time;
    c.start_phase = a.origin ? 0.0 : 0.5;
    c.duration = c.end_time - c.start_time;
    Eigen::Vector2d g0 = interpolate(tr.ground, clip.frame_time, c.start_time);
    Eigen::Vector2d g1 = interpolate(tr.ground, clip.frame_time, c.end_time);
    c.stride_length = (g1 - g0).norm();
    c.speed = c.stride_length / c.duration;
    // Plausibility: a real stride has a sensible duration and speed, and the legs pass each
    // other by at least min_step_m each way.
    size_t i0 = size_t(std::ceil(c.start_time / clip.frame_time));
    size_t i1 = std::min(n - 1, size_t(std::floor(c.end_time / clip.frame_time)));
    double lo = 0, hi = 0;
    for (size_t i = i0; i <= i1; ++i) {
      lo = std::min(lo, tr.phase_signal[i]);
      hi = std::max(hi, tr.phase_signal[i]);
    }
    if (c.duration < params.min_duration_s || c.duration > params.max_duration_s ||
        c.speed < params.min_speed || hi < params.min_step_m || -lo < params.min_step_m)
      continue;
    for (int s = 0; s < params.samples; ++s) {
      double phi = double(s) / params.samples;
      // Fraction of the cycle from its own start, then time between the bracketing crossings.
      double u = std::fmod(phi - c.start_phase + 1.0, 1.0);
      double t = u < 0.5 ? a.time + (m.time - a.time) * u / 0.5
                         : m.time + (b.time - m.time) * (u - 0.5) / 0.5;
      Pose world = canonical_pose(map, world_positions_at(clip, t));
      Eigen::Vector2d heading = interpolate(tr.heading, clip.frame_time, t);
      c.poses.push_back(to_body_frame(world, horizontal(world[Joint::Hips]), heading, tr.floor_z));
    }
    cycles.push_back(std::move(c));
  }
  return cycles;
}

std::vector<Mode> label_modes(const BodyTrack &track, const std::vector<Cycle> &cycles, Mode moving,
                              double stand_speed)
{
  if (moving == Mode::Stand)
    throw std::invalid_argument("label_modes: the moving mode must be Walk or Run");
  std::vector<Mode> labels(track.time.size(), Mode::Stand);
  for (size_t i = 0; i < labels.size(); ++i) {
    bool in_cycle = false;
    for (const Cycle &c : cycles)
      in_cycle = in_cycle || (track.time[i] >= c.start_time && track.time[i] <= c.end_time);
    if (in_cycle || track.speed[i] >= stand_speed)
      labels[i] = moving;
  }
  return labels;
}

} // namespace locomotion
