// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/synth_motion.hpp"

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

// Linear interpolation of a per-frame series at clip time t (clamped to the clip).
template <typename T> T at_time(const std::vector<T> &v, double frame_time, double t)
{
  double x = std::clamp(t / frame_time, 0.0, double(v.size() - 1));
  size_t i = std::min(size_t(x), v.size() - 1);
  if (i + 1 >= v.size())
    return v[i];
  double w = x - double(i);
  return v[i] * (1.0 - w) + v[i + 1] * w;
}

Pose mix(const Pose &a, const Pose &b, double w)
{
  Pose out;
  for (size_t j = 0; j < size_t(kJointCount); ++j)
    out.joints[j] = a.joints[j] * (1.0 - w) + b.joints[j] * w;
  return out;
}

// Phase-origin times: the forward ankle separation goes from clearly negative to clearly
// positive; the origin is its last zero crossing before that (as extract_cycles finds them).
std::vector<double> origin_times(const BodyTrack &tr, double hysteresis)
{
  std::vector<double> out;
  int state = 0;
  size_t last_zero = 0;
  for (size_t i = 1; i < tr.time.size(); ++i) {
    const double a = tr.phase_signal[i - 1], b = tr.phase_signal[i];
    if ((a < 0) != (b < 0))
      last_zero = i;
    int now = b > hysteresis ? 1 : b < -hysteresis ? -1 : state;
    if (now == 1 && state == -1 && last_zero > 0) {
      double s0 = tr.phase_signal[last_zero - 1], s1 = tr.phase_signal[last_zero];
      double w = s0 == s1 ? 0.0 : std::clamp(s0 / (s0 - s1), 0.0, 1.0);
      out.push_back(tr.time[last_zero - 1] + w * (tr.time[last_zero] - tr.time[last_zero - 1]));
    }
    state = now;
  }
  return out;
}

double smoothstep(double x)
{
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

double wrap_angle(double a)
{
  return std::remainder(a, 2.0 * M_PI);
}

} // namespace

ClipLoop::ClipLoop(const std::string &path, Mode mode) : mode_(mode), clip_(read_bvh(path))
{
  map_ = map_joints(clip_);
  const CycleParams params;
  BodyTrack tr = body_track(clip_, params);
  stature_ = tr.stature_m;
  floor_z_ = tr.floor_z;
  const size_t n = tr.time.size();

  if (mode == Mode::Stand) {
    // Standing has no cycles: the body frame is fixed at the mean hips position and facing, so
    // the natural sway stays, and the loop closes where the pose best matches the first frame.
    Eigen::Vector2d origin = Eigen::Vector2d::Zero(), facing = Eigen::Vector2d::Zero();
    for (const Pose &p : tr.world) {
      origin += horizontal(p[Joint::Hips]);
      facing += pelvis_facing(p);
    }
    stand_origin_ = origin / double(n);
    stand_facing_ = facing.norm() > 1e-9 ? facing.normalized() : Eigen::Vector2d(1, 0);
    size_t best = n - 1;
    double best_err = 1e300;
    for (size_t i = n / 2; i < n; ++i) {
      double err = 0;
      for (size_t j = 0; j < size_t(kJointCount); ++j)
        err += (tr.world[i].joints[j] - tr.world[0].joints[j]).squaredNorm();
      if (err < best_err) {
        best_err = err;
        best = i;
      }
    }
    t0_ = 0;
    t1_ = tr.time[best];
    if (t1_ <= 0)
      throw std::runtime_error(path + ": a standing clip needs at least 2 frames");
  } else {
    std::vector<Cycle> cycles = extract_cycles(clip_, params);
    // Cycles from extract_cycles overlap by half a cycle; a loop is a chain of cycles each
    // starting where the previous ended, so the seam falls on a leg crossing.
    size_t best_first = 0, best_count = 0;
    for (size_t i = 0; i < cycles.size(); ++i) {
      size_t count = 1, last = i;
      for (bool grown = true; grown;) {
        grown = false;
        for (size_t k = last + 1; k < cycles.size(); ++k)
          if (std::abs(cycles[k].start_time - cycles[last].end_time) < 1e-9) {
            last = k;
            ++count;
            grown = true;
            break;
          }
      }
      if (count > best_count) {
        best_count = count;
        best_first = i;
      }
    }
    if (best_count == 0)
      throw std::runtime_error(path + ": no complete " + std::string(mode_name(mode)) +
                               " cycle found (the legs must pass each other three times); "
                               "choose a longer " +
                               mode_name(mode) + " clip");
    t0_ = cycles[best_first].start_time;
    t1_ = t0_ + 0;
    for (size_t i = best_first, left = best_count; left > 0; --left) {
      t1_ = cycles[i].end_time;
      for (size_t k = i + 1; k < cycles.size(); ++k)
        if (std::abs(cycles[k].start_time - t1_) < 1e-9) {
          i = k;
          break;
        }
    }
    for (double t : origin_times(tr, params.crossing_hysteresis_m))
      if (t >= t0_ - 1e-9 && t < t1_ - 1e-9)
        origins_.push_back(std::max(t, t0_));
    if (origins_.empty())
      throw std::runtime_error(path + ": no phase origin (right ankle passing the left going "
                                      "forward) inside the loop of whole cycles");
    heading_ = tr.heading;
    forward_.assign(n, 0.0);
    for (size_t i = 1; i < n; ++i)
      forward_[i] = forward_[i - 1] + (tr.ground[i] - tr.ground[i - 1]).dot(tr.heading[i]);
    loop_distance_ =
        at_time(forward_, clip_.frame_time, t1_) - at_time(forward_, clip_.frame_time, t0_);
  }
  Pose a = raw_pose(t0_), b = raw_pose(t1_);
  for (size_t j = 0; j < size_t(kJointCount); ++j)
    seam_.joints[j] = b.joints[j] - a.joints[j];
}

double ClipLoop::wrap(double tau) const
{
  double w = std::fmod(tau, length());
  return w < 0 ? w + length() : w;
}

Pose ClipLoop::raw_pose(double t) const
{
  Pose world = canonical_pose(map_, world_positions_at(clip_, t));
  if (mode_ == Mode::Stand)
    return to_body_frame(world, stand_origin_, stand_facing_, floor_z_);
  Eigen::Vector2d h = at_time(heading_, clip_.frame_time, t);
  h = h.norm() > 1e-9 ? h.normalized() : Eigen::Vector2d(1, 0);
  return to_body_frame(world, horizontal(world[Joint::Hips]), h, floor_z_);
}

Pose ClipLoop::pose(double tau) const
{
  const double w = wrap(tau);
  Pose p = raw_pose(t0_ + w);
  const double k = w / length();
  for (size_t j = 0; j < size_t(kJointCount); ++j)
    p.joints[j] -= k * seam_.joints[j];
  return p;
}

double ClipLoop::distance(double tau) const
{
  if (mode_ == Mode::Stand)
    return 0.0;
  const double laps = std::floor(tau / length());
  return laps * loop_distance_ + at_time(forward_, clip_.frame_time, t0_ + wrap(tau)) -
         at_time(forward_, clip_.frame_time, t0_);
}

double ClipLoop::phi(double tau) const
{
  if (mode_ == Mode::Stand)
    return 0.0;
  const double t = t0_ + wrap(tau);
  const size_t n = origins_.size();
  auto after = std::upper_bound(origins_.begin(), origins_.end(), t);
  double prev, next;
  if (after == origins_.begin()) {
    prev = origins_[n - 1] - length();
    next = origins_[0];
  } else {
    size_t k = size_t(after - origins_.begin()) - 1;
    prev = origins_[k];
    next = k + 1 < n ? origins_[k + 1] : origins_[0] + length();
  }
  double phi = (t - prev) / (next - prev);
  return std::clamp(phi - std::floor(phi), 0.0, std::nextafter(1.0, 0.0));
}

double ClipLoop::time_of_phi(double phi0) const
{
  if (mode_ == Mode::Stand)
    return 0.0;
  phi0 -= std::floor(phi0);
  const double next = origins_.size() > 1 ? origins_[1] : origins_[0] + length();
  return wrap(origins_[0] + phi0 * (next - origins_[0]) - t0_);
}

const ClipLoop &ClipLibrary::get(const std::string &path, Mode mode)
{
  auto key = std::make_pair(path, int(mode));
  auto it = loops_.find(key);
  if (it == loops_.end())
    it = loops_.emplace(key, std::make_unique<ClipLoop>(path, mode)).first;
  return *it->second;
}

std::vector<PersonState> simulate_person(const ScenePerson &person, const Scene &scene,
                                         ClipLibrary &clips)
{
  const size_t K = person.segments.size();
  if (K == 0)
    throw std::invalid_argument("person " + std::to_string(person.id) + " has no segments");
  std::vector<const ClipLoop *> loop(K);
  std::vector<double> begin(K + 1, 0.0), tau0(K), rate(K), scale(K), blend(K, 0.0);
  for (size_t k = 0; k < K; ++k) {
    const SceneSegment &s = person.segments[k];
    loop[k] = &clips.get(s.clip_path, s.mode);
    begin[k + 1] = begin[k] + s.duration;
    rate[k] = s.speed_scale;
    scale[k] = person.height / loop[k]->stature();
    // A blend never outlasts either segment, so at most two segments mix at any time.
    if (k > 0)
      blend[k] = std::min({scene.blend_s, s.duration, person.segments[k - 1].duration});
  }
  auto tau = [&](size_t k, double u) { return tau0[k] + std::max(0.0, u - begin[k]) * rate[k]; };
  // Walking starts at the phase origin (legs together); walk ↔ run keeps the phase so the
  // legs do not jump.
  for (size_t k = 0; k < K; ++k) {
    const bool moving = person.segments[k].mode != Mode::Stand;
    const bool prev_moving = k > 0 && person.segments[k - 1].mode != Mode::Stand;
    tau0[k] = !moving       ? 0.0
              : prev_moving ? loop[k]->time_of_phi(loop[k - 1]->phi(tau(k - 1, begin[k])))
                            : loop[k]->time_of_phi(0.0);
  }
  auto dist = [&](size_t k, double u) { return loop[k]->distance(tau(k, u)) * scale[k]; };
  auto weight = [&](size_t k, double u) {
    return k == 0 || blend[k] <= 0 ? 1.0 : smoothstep((u - begin[k]) / blend[k]);
  };

  const int frames = scene.frame_count();
  std::vector<PersonState> out(size_t(std::max(0, frames)));
  bool started = false;
  Eigen::Vector2d pos = person.start;
  double theta = person.heading, prev_u = 0;
  size_t waypoint = 0, waypoint_segment = 0;
  for (int f = 0; f < frames; ++f) {
    const double u = f / scene.fps - person.start_time;
    if (u < 0 || u >= begin[K])
      continue;
    size_t k = size_t(std::upper_bound(begin.begin(), begin.end(), u) - begin.begin()) - 1;
    k = std::min(k, K - 1);
    const double w = weight(k, u);
    if (!started) {
      started = true;
      prev_u = u;
    }
    // Forward distance this frame: each segment's own root motion (none in place), blended.
    const auto moves = [&](size_t j) { return person.segments[j].in_place ? 0.0 : 1.0; };
    double step = w * moves(k) * (dist(k, u) - dist(k, std::max(prev_u, begin[k])));
    if (w < 1.0)
      step += (1.0 - w) * moves(k - 1) * (dist(k - 1, u) - dist(k - 1, prev_u));
    // Turn towards the segment's waypoint or heading, only while moving (no turning on the spot).
    const SceneSegment &seg = person.segments[k];
    if (waypoint_segment != k) {
      waypoint_segment = k;
      waypoint = 0;
    }
    std::optional<double> desired = seg.heading;
    if (!seg.waypoints.empty()) {
      const double speed = loop[k]->speed() * rate[k] * scale[k];
      const double reach = std::max(0.5, 1.2 * speed / scene.max_turn_rate);
      while (waypoint < seg.waypoints.size() && (seg.waypoints[waypoint] - pos).norm() < reach)
        ++waypoint;
      if (waypoint < seg.waypoints.size()) {
        Eigen::Vector2d d = seg.waypoints[waypoint] - pos;
        desired = std::atan2(d.y(), d.x());
      }
    }
    const double dt = u - prev_u;
    if (desired && step > 1e-9) {
      const double max_turn = scene.max_turn_rate * dt;
      theta += std::clamp(wrap_angle(*desired - theta), -max_turn, max_turn);
    }
    theta = wrap_angle(theta);
    const Eigen::Vector2d ahead(std::cos(theta), std::sin(theta)), left(-ahead.y(), ahead.x());
    pos += step * ahead;
    prev_u = u;

    Pose body = loop[k]->pose(tau(k, u));
    for (auto &j : body.joints)
      j *= scale[k];
    double speed = moves(k) * loop[k]->speed() * rate[k] * scale[k];
    if (w < 1.0) {
      Pose before = loop[k - 1]->pose(tau(k - 1, u));
      for (auto &j : before.joints)
        j *= scale[k - 1];
      body = mix(before, body, w);
      speed =
          (1 - w) * moves(k - 1) * loop[k - 1]->speed() * rate[k - 1] * scale[k - 1] + w * speed;
    }
    PersonState &st = out[size_t(f)];
    st.present = true;
    for (size_t j = 0; j < size_t(kJointCount); ++j) {
      const Eigen::Vector3d &b = body.joints[j];
      Eigen::Vector2d g = pos + b.x() * ahead + b.y() * left;
      st.world.joints[j] = Eigen::Vector3d(g.x(), g.y(), b.z());
    }
    st.ground = pos;
    st.heading = theta;
    st.speed = speed;
    st.mode = seg.mode;
    st.phi = loop[k]->phi(tau(k, u));
    st.segment = int(k);
  }
  return out;
}

} // namespace locomotion
