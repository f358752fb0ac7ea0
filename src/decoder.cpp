// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/decoder.hpp"

#include "locomotion/phase_fit.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

namespace locomotion
{

namespace
{

// The pose of a state (or of a continuous phase) for a track, in the world and in the image.
void place(const LocomotionModel &model, const Camera &camera, Mode mode, double phi,
           DecodedTrack &d)
{
  const double height = std::clamp(d.track.height, 1.0, 2.3);
  d.joints3d = place_pose(model.pose(mode, phi, height), d.track.ground, d.track.heading);
  for (int j = 0; j < kJointCount; ++j)
    d.joints2d[size_t(j)] = camera.project(d.joints3d.joints[size_t(j)]);
}

} // namespace

std::array<double, kStates> template_log_likelihood(const TemplateMatch *match,
                                                    const DecoderParams &params)
{
  std::array<double, kStates> ll{};
  const bool informative = match && match->valid_samples >= params.min_samples;
  // Without templates every state is as likely as any other: only the prior decides.
  if (!informative)
    return ll;
  const double s = params.sigma;
  const double log_norm = -std::log(std::sqrt(2.0 * M_PI) * s);
  for (int q = 0; q < kCycleStates; ++q) {
    const double d = match->distance[size_t(q)];
    ll[size_t(q)] = log_norm - d * d / (2.0 * s * s);
  }
  // Fixed: P(o | stand) = 1, measured against the moving states' normalisation.
  if (params.stand == StandLikelihood::StillTemplate && std::isfinite(match->still_distance)) {
    const double d = match->still_distance;
    ll[kStandState] = log_norm - d * d / (2.0 * s * s);
  }
  return ll;
}

double silhouette_weight(const Camera &camera, const Eigen::Vector2d &ground, double heading,
                         double weight)
{
  if (!(weight > 0))
    return 0.0;
  const Eigen::Vector2d sight = ground - camera.centre().head<2>();
  const double n = sight.norm();
  if (!(n > 1e-9) || !std::isfinite(heading))
    return weight;
  const double c = (std::cos(heading) * sight.x() + std::sin(heading) * sight.y()) / n;
  return weight * c * c;
}

void add_silhouette_log_likelihood(std::array<double, kStates> &ll, const TemplateMatch &match,
                                   double weight, const DecoderParams &params)
{
  if (!(weight > 0) || match.silhouette_samples < params.min_samples)
    return;
  const double k = weight / (2.0 * params.sigma * params.sigma);
  for (const ModeInfo &m : kModes) {
    if (!m.cyclic())
      continue;
    const int first = state_of(m.mode, 0);
    // A state without a distance counts as the worst fit there can be (1).
    auto d2 = [&](int p) {
      const double d = match.silhouette[size_t(first + p)];
      return std::isfinite(d) ? d * d : 1.0;
    };
    double best = INFINITY;
    for (int p = 0; p < m.phases; ++p)
      best = std::min(best, d2(p));
    // The Gaussian divided by its mean over the mode's phases (taken about the best, so that
    // exp cannot underflow): a ratio whose mean over the phases is 1 moves belief between the
    // phases of a mode and not between modes. Taken relative to the best phase alone instead
    // (every other phase only loses), walking lost to standing: vtest 0-399 walk/stand balanced
    // accuracy 0.969 at weight 1 but 0.5 % of walking called standing (0.3 %), and 6 walking
    // frames of other_subject_10fps decided standing.
    double mean = 0;
    for (int p = 0; p < m.phases; ++p)
      mean += std::exp(-k * (d2(p) - best));
    const double log_mean = std::log(mean / m.phases) - k * best;
    for (int p = 0; p < m.phases; ++p)
      ll[size_t(first + p)] += -k * d2(p) - log_mean;
  }
}

std::array<double, kStates> state_log_likelihood(const TemplateMatch *match, double speed,
                                                 const SpeedPrior &prior,
                                                 const DecoderParams &params)
{
  std::array<double, kStates> ll = template_log_likelihood(match, params);
  const double v = std::isfinite(speed) ? std::max(0.0, speed) : 0.0;
  add_speed_log_likelihood(ll, v, prior);
  return ll;
}

void add_speed_log_likelihood(std::array<double, kStates> &ll, double speed,
                              const SpeedPrior &prior)
{
  double by_mode[kModeCount];
  for (const ModeInfo &m : kModes)
    by_mode[int(m.mode)] = prior.log_p(m.mode, speed);
  for (int q = 0; q < kStates; ++q)
    ll[size_t(q)] += by_mode[int(mode_of(q))];
}

namespace
{

// The smallest template distance of a match (infinite when none is finite).
double best_distance(const TemplateMatch &m)
{
  const int b = m.best();
  return b >= 0 ? m.distance[size_t(b)] : INFINITY;
}

// The speed over samples [lo, hi] of a track: the slope of a least-squares line through the
// ground positions of the samples that were seen, in m/s; NaN with fewer than two of them.
template <typename Samples>
double window_speed(const Samples &recent, size_t lo, size_t hi, double fps)
{
  double n = 0, st = 0;
  Eigen::Vector2d sg = Eigen::Vector2d::Zero();
  for (size_t k = lo; k <= hi; ++k)
    if (!recent[k].lost) {
      n += 1;
      st += double(k);
      sg += recent[k].ground;
    }
  if (n < 2)
    return NAN;
  const double mt = st / n;
  const Eigen::Vector2d mg = sg / n;
  double stt = 0;
  Eigen::Vector2d stg = Eigen::Vector2d::Zero();
  for (size_t k = lo; k <= hi; ++k)
    if (!recent[k].lost) {
      stt += (double(k) - mt) * (double(k) - mt);
      stg += (double(k) - mt) * (recent[k].ground - mg);
    }
  return stt > 0 ? (stg / stt).norm() * fps : NAN;
}

} // namespace

LocomotionDecoder::LocomotionDecoder(const LocomotionModel &model, const Camera &camera, double fps,
                                     const DecoderParams &params)
    : model_(model), camera_(camera), fps_(fps), params_(params),
      hfsm_(model.cycle_duration(Mode::Walk), model.cycle_duration(Mode::Run), fps, params.hfsm),
      prior_(params.speed), templates_(model, fps, params.templates)
{
  if (!(params.speed_window_s >= 0) || !std::isfinite(params.speed_window_s))
    throw std::invalid_argument(
        "LocomotionDecoder: speed_window_s must be 0 or more seconds, got " +
        std::to_string(params.speed_window_s));
  if (!(params.heading_search_deg >= 0) || !(params.heading_search_deg <= 90))
    throw std::invalid_argument("LocomotionDecoder: heading_search_deg must be 0 to 90 degrees, "
                                "got " +
                                std::to_string(params.heading_search_deg));
  if (!(params.heading_search_time_s >= 0) || !std::isfinite(params.heading_search_time_s))
    throw std::invalid_argument(
        "LocomotionDecoder: heading_search_time_s must be 0 or more seconds, got " +
        std::to_string(params.heading_search_time_s));
  if (!(params.sigma > 0))
    throw std::invalid_argument("LocomotionDecoder: sigma must be positive, got " +
                                std::to_string(params.sigma));
  if (params.latency < 0)
    throw std::invalid_argument("LocomotionDecoder: latency must be 0 or more frames, got " +
                                std::to_string(params.latency));
  // A centred window needs a frame on each side of the decided one; below that, the tracker's
  // speed.
  const int half = int(std::lround(0.5 * params.speed_window_s * fps));
  speed_half_window_ = half >= 1 ? std::min(half, params.latency) : 0;
  if (params.heading_search_time_s > 0)
    heading_rate_ = 1.0 - std::exp(-1.0 / (params.heading_search_time_s * fps));
  if (!(params.facing_search_speed >= 0) || !std::isfinite(params.facing_search_speed) ||
      params.facing_directions < 2 || params.facing_directions > 64 ||
      !(params.facing_time_s > 0) || !std::isfinite(params.facing_time_s) ||
      !(params.facing_switch_margin >= 0 && params.facing_switch_margin < 1))
    throw std::invalid_argument(
        "LocomotionDecoder: the facing search needs a speed of 0 or more m/s, 2-64 directions, "
        "a positive time and a switch margin in [0, 1)");
}

CadenceMeter LocomotionDecoder::new_cadence_meter() const
{
  // Two seconds hold two or more cycles of a walk; half a second is the least that gives a
  // slope the phase steps of one frame do not swamp.
  const int window = std::max(2, int(std::lround(2.0 * fps_)));
  return CadenceMeter(window, std::clamp(int(std::lround(0.5 * fps_)), 2, window));
}

bool LocomotionDecoder::searches_facing(const TrackObservation &t) const
{
  return !params_.speed.enabled && t.speed < params_.facing_search_speed;
}

double LocomotionDecoder::match_facing(TrackState &ts, TemplatePlacement place,
                                       const FlowField &flow)
{
  const int n = params_.facing_directions;
  if (ts.facing_cost.size() != size_t(n)) {
    ts.facing_cost.assign(size_t(n), NAN);
    ts.facing = -1;
  }
  const double rate = std::min(1.0, 1.0 / (params_.facing_time_s * fps_));
  const double step = 2 * M_PI / n;
  int best = -1;
  for (int i = 0; i < n; ++i) {
    place.heading = i * step;
    const TemplateMatch &m = templates_.match(camera_, place, flow);
    const int b = m.best();
    if (b < 0)
      continue; // no valid flow: this frame says nothing of the facing
    double &cost = ts.facing_cost[size_t(i)];
    cost = std::isnan(cost) ? m.distance[size_t(b)] : cost + rate * (m.distance[size_t(b)] - cost);
    if (best < 0 || cost < ts.facing_cost[size_t(best)])
      best = i;
  }
  if (best >= 0 &&
      (ts.facing < 0 || ts.facing_cost[size_t(best)] <
                            (1 - params_.facing_switch_margin) * ts.facing_cost[size_t(ts.facing)]))
    ts.facing = best;
  const int use = ts.facing < 0 ? 0 : ts.facing;
  place.heading = use * step;
  ts.match = templates_.match(camera_, place, flow);
  return place.heading;
}

std::array<double, kStates> LocomotionDecoder::evidence(const TrackState &ts, size_t k) const
{
  const int h = speed_half_window_;
  const size_t n = ts.recent.size();
  const Sample &s = ts.recent[k];
  std::array<double, kStates> ll = s.template_ll;
  if (s.lost)
    return ll;
  // The speed over the frames within h of this one that have come (centred once h later frames
  // are here), else the tracker's.
  const double centred = h > 0 ? window_speed(ts.recent, k >= size_t(h) ? k - size_t(h) : 0,
                                              std::min(n - 1, k + size_t(h)), fps_)
                               : NAN;
  add_speed_log_likelihood(ll, std::max(0.0, std::isfinite(centred) ? centred : s.tracker_speed),
                           prior_);
  return ll;
}

void LocomotionDecoder::push_oldest(TrackState &ts)
{
  const std::array<double, kStates> ll = evidence(ts, ts.recent.size() - size_t(ts.unpushed));
  ts.viterbi.push(ll.data());
  --ts.unpushed;
}

Decision LocomotionDecoder::decide(TrackState &ts, int lag)
{
  if (ts.unpushed == 0)
    return ts.viterbi.decide(lag);
  // The frames whose speed window is not complete yet go in with the speed measured so far, for
  // this decision only: the decision sees as far ahead as the latency allows.
  ts.viterbi.mark(ts.mark);
  const size_t n = ts.recent.size();
  for (size_t k = n - size_t(ts.unpushed); k < n; ++k) {
    const std::array<double, kStates> ll = evidence(ts, k);
    ts.viterbi.push(ll.data());
  }
  const Decision d = ts.viterbi.decide(lag);
  ts.viterbi.rewind(ts.mark);
  return d;
}

const TemplateMatch *LocomotionDecoder::last_match(int id) const
{
  auto it = tracks_.find(id);
  return it != tracks_.end() && it->second.has_match ? &it->second.match : nullptr;
}

void LocomotionDecoder::fill(DecodedTrack &d, int state, const Decision &dec, double phi) const
{
  d.state = state;
  d.mode = mode_of(state);
  d.phase = phase_of(state);
  d.phi = d.mode == Mode::Stand ? 0.0 : phi;
  d.confidence = dec.group_confidence;
  d.phase_confidence = dec.confidence;
  place(model_, camera_, d.mode, d.phi, d);
}

// The phase centre of a state, as its templates are rendered.
static double phase_centre(int state)
{
  const ModeInfo &m = mode_info(mode_of(state));
  return m.cyclic() ? (phase_of(state) + 0.5) / m.phases : 0.0;
}

void LocomotionDecoder::end_track(int id)
{
  auto it = tracks_.find(id);
  if (it == tracks_.end())
    return;
  ViterbiDecoder &v = it->second.viterbi;
  while (it->second.unpushed > 0)
    push_oldest(it->second);
  // Held frames of this track, decided on its final best path.
  int waiting = 0;
  for (const Held &h : pending_)
    for (const Slot &s : h.slots)
      waiting += !s.done && s.decided.track.id == id;
  if (waiting > 0) {
    const std::vector<Decision> tail = v.tail(waiting);
    int k = 0;
    for (Held &h : pending_)
      for (Slot &s : h.slots)
        if (!s.done && s.decided.track.id == id) {
          const Decision &dec = tail[size_t(k++)];
          fill(s.decided, dec.state, dec, phase_centre(dec.state));
          s.done = true;
        }
  }
  if (params_.keep_sequence) {
    lives_.at(it->second.life).path = v.best_path();
  }
  tracks_.erase(it);
}

void LocomotionDecoder::release_front(DecodedFrame &out)
{
  Held &h = pending_.front();
  out.frame = h.frame;
  out.tracks.clear();
  for (Slot &s : h.slots) {
    if (!s.done) {
      TrackState &ts = tracks_.at(s.decided.track.id);
      // The track's newest frame is the newest pushed: the lag is the frame distance.
      const Decision dec = decide(ts, int(next_frame_ - 1 - h.frame));
      fill(s.decided, dec.state, dec, phase_centre(dec.state));
      s.done = true;
    }
    if (!s.lost) {
      auto meter = cadence_.find(s.decided.track.id);
      if (meter == cadence_.end())
        meter = cadence_.emplace(s.decided.track.id, new_cadence_meter()).first;
      s.decided.cadence =
          meter->second.push(h.frame, s.decided.mode != Mode::Stand, s.decided.phi, fps_);
      out.tracks.push_back(s.decided);
    }
  }
  // Meters of tracks that have ended and have left their last frame.
  for (auto it = cadence_.begin(); it != cadence_.end();) {
    const int id = it->first;
    const bool released = std::any_of(out.tracks.begin(), out.tracks.end(),
                                      [id](const DecodedTrack &d) { return d.track.id == id; });
    it = released || tracks_.count(id) ? std::next(it) : cadence_.erase(it);
  }
  spare_.push_back(std::move(h));
  pending_.erase(pending_.begin());
}

std::vector<DecodedFrame> LocomotionDecoder::push(std::int64_t frame,
                                                  const std::vector<TrackObservation> &tracks)
{
  std::vector<DecodedFrame> decided;
  push(frame, tracks, decided);
  return decided;
}

void LocomotionDecoder::push(std::int64_t frame, const std::vector<TrackObservation> &tracks,
                             std::vector<DecodedFrame> &decided)
{
  if (next_frame_ >= 0 && frame != next_frame_)
    throw std::invalid_argument("LocomotionDecoder::push: frame " + std::to_string(frame) +
                                " after frame " + std::to_string(next_frame_ - 1) +
                                "; frames must be numbered one after another");
  for (size_t i = 0; i < tracks.size(); ++i)
    for (size_t k = 0; k < i; ++k)
      if (tracks[i].id == tracks[k].id)
        throw std::invalid_argument("LocomotionDecoder::push: track id " +
                                    std::to_string(tracks[i].id) + " twice in frame " +
                                    std::to_string(frame));
  for (const TrackObservation &t : tracks)
    if (!t.ground.allFinite() || !t.velocity.allFinite() || !std::isfinite(t.heading) ||
        !std::isfinite(t.height) || !(t.height > 0) || !std::isfinite(t.speed))
      throw std::invalid_argument("LocomotionDecoder::push: track " + std::to_string(t.id) +
                                  " in frame " + std::to_string(frame) +
                                  " has a non-finite position, velocity, heading, height or speed");
  // The flow is checked here too, as MotionTemplates::match would, so that a bad field throws
  // before any track has been ended or pushed.
  for (const TrackObservation &t : tracks)
    if (t.flow && t.flow->cols > 0 && t.flow->rows > 0) {
      const size_t n = size_t(t.flow->cols) * size_t(t.flow->rows);
      if (t.flow->step < 1 || t.flow->vectors.size() != n || t.flow->valid.size() != n)
        throw std::invalid_argument("LocomotionDecoder::push: track " + std::to_string(t.id) +
                                    " in frame " + std::to_string(frame) +
                                    " has a malformed flow field (step must be >= 1 and "
                                    "vectors/valid must hold cols × rows samples)");
    }
  next_frame_ = frame + 1;

  // Tracks that have ended.
  ended_.clear();
  for (const auto &[id, ts] : tracks_) {
    (void)ts;
    if (std::none_of(tracks.begin(), tracks.end(),
                     [id = id](const TrackObservation &t) { return t.id == id; }))
      ended_.push_back(id);
  }
  for (int id : ended_)
    end_track(id);

  Held held;
  if (!spare_.empty()) {
    held = std::move(spare_.back());
    spare_.pop_back();
    held.slots.clear();
  }
  held.frame = frame;
  const int history = params_.keep_sequence ? 0 : params_.latency + 1;
  for (const TrackObservation &t : tracks) {
    auto it = tracks_.find(t.id);
    if (it == tracks_.end()) {
      const TrackState fresh{
          ViterbiDecoder(hfsm_, history), frame, {}, false, lives_.size(), {}, 0, {}};
      it = tracks_.emplace(t.id, fresh).first;
      if (params_.keep_sequence) {
        lives_.emplace_back();
        lives_.back().first_frame = frame;
      }
    }
    TrackState &ts = it->second;
    const TemplateMatch *match = nullptr;
    std::optional<double> facing; // the searched facing, when searched
    if (!t.lost && t.flow && t.flow->cols > 0 && t.flow->rows > 0) {
      TemplatePlacement p;
      p.ground = t.ground;
      p.velocity = t.velocity;
      p.heading = t.heading;
      p.height = std::clamp(t.height, 1.0, 2.3);
      p.foot_px = t.foot_px;
      if (searches_facing(t)) {
        facing = match_facing(ts, p, *t.flow); // supersedes heading_search_deg
      } else {
        ts.match = templates_.match(camera_, p, *t.flow);
        if (params_.heading_search_deg > 0) {
          // The templates turned either way too. Each heading's best distance is averaged over
          // heading_search_time_s, and the frame's evidence is the match at the heading of the
          // lowest average (the tracker's own on ties).
          const double tracked = p.heading, turn = params_.heading_search_deg * M_PI / 180.0;
          const std::array<double, 3> headings{tracked, tracked - turn, tracked + turn};
          std::array<TemplateMatch, 2> turned;
          size_t chosen = 0;
          for (size_t h = 0; h < headings.size(); ++h) {
            if (h > 0) {
              p.heading = headings[h];
              turned[h - 1] = templates_.match(camera_, p, *t.flow);
            }
            const double d = best_distance(h == 0 ? ts.match : turned[h - 1]);
            double &cost = ts.heading_cost[h];
            if (std::isfinite(d))
              cost = std::isfinite(cost) ? cost + heading_rate_ * (d - cost) : d;
            if (std::isfinite(cost) && !(ts.heading_cost[chosen] <= cost))
              chosen = h;
          }
          if (chosen > 0)
            ts.match = turned[chosen - 1];
          // The silhouette reads the templates where the last match() placed them.
          p.heading = headings[chosen];
          if (params_.silhouette_weight > 0 && t.mask && chosen != headings.size() - 1)
            ts.match = templates_.match(camera_, p, *t.flow);
        }
      }
      if (params_.silhouette_weight > 0 && t.mask)
        ts.match = templates_.match_silhouette(*t.mask);
      ts.has_match = true;
      match = &ts.match;
    } else {
      ts.has_match = false;
    }
    // The template evidence now (the flow lives only during this call); the speed's once the
    // frames after this one have come.
    Sample sample;
    if (!t.lost) {
      sample.template_ll = template_log_likelihood(match, params_);
      if (match)
        add_silhouette_log_likelihood(sample.template_ll, *match,
                                      silhouette_weight(camera_, t.ground,
                                                        facing.value_or(t.heading),
                                                        params_.silhouette_weight),
                                      params_);
    }
    sample.ground = t.ground;
    sample.tracker_speed = t.speed;
    sample.lost = t.lost;
    const size_t window = size_t(2 * speed_half_window_ + 1);
    if (ts.recent.size() == window)
      ts.recent.erase(ts.recent.begin());
    ts.recent.push_back(sample);
    ++ts.unpushed;
    if (ts.unpushed > speed_half_window_)
      push_oldest(ts);

    held.slots.emplace_back();
    Slot &s = held.slots.back();
    s.decided.track = t;
    s.decided.track.flow = nullptr;
    s.decided.track.mask = nullptr;
    if (facing)
      s.decided.track.heading = *facing;
    s.lost = t.lost;
    if (params_.keep_sequence)
      lives_.at(ts.life).observed.push_back(s.decided.track);
  }
  pending_.push_back(std::move(held));
  if (params_.keep_sequence)
    frames_seen_.push_back(frame);

  size_t n = 0;
  while (int(pending_.size()) > params_.latency) {
    if (decided.size() <= n)
      decided.emplace_back();
    release_front(decided[n++]);
  }
  decided.resize(n);
}

std::vector<DecodedFrame> LocomotionDecoder::finish()
{
  ended_.clear();
  for (const auto &[id, ts] : tracks_) {
    (void)ts;
    ended_.push_back(id);
  }
  for (int id : ended_)
    end_track(id);
  std::vector<DecodedFrame> out(pending_.size());
  for (DecodedFrame &d : out)
    release_front(d);
  return out;
}

void LocomotionDecoder::reset()
{
  tracks_.clear();
  pending_.clear();
  spare_.clear();
  lives_.clear();
  frames_seen_.clear();
  cadence_.clear();
  next_frame_ = -1;
}

std::vector<DecodedFrame> LocomotionDecoder::whole_sequence(bool smooth) const
{
  if (!params_.keep_sequence)
    throw std::logic_error("LocomotionDecoder::whole_sequence needs keep_sequence");
  if (!tracks_.empty())
    throw std::logic_error("LocomotionDecoder::whole_sequence: call finish() first");
  std::vector<DecodedFrame> out(frames_seen_.size());
  const std::int64_t first = frames_seen_.empty() ? 0 : frames_seen_.front();
  for (size_t i = 0; i < out.size(); ++i)
    out[i].frame = frames_seen_[i];
  for (const Life &life : lives_) {
    std::vector<int> states(life.path.size());
    for (size_t k = 0; k < states.size(); ++k)
      states[k] = life.path[k].state;
    PhaseFit fit;
    if (smooth)
      // Lines through about two cycles each (see fit_phases).
      fit = fit_phases(states, 8, int(std::lround(model_.cycle_duration(Mode::Walk) * fps_)));
    CadenceMeter cadence = new_cadence_meter();
    for (size_t k = 0; k < life.path.size() && k < life.observed.size(); ++k) {
      if (life.observed[k].lost)
        continue;
      DecodedTrack d;
      d.track = life.observed[k];
      int state = states[k];
      double phi = phase_centre(state);
      if (smooth && mode_of(state) != Mode::Stand) {
        // The fit runs through the decoded phase numbers; a phase's centre is half a phase on.
        const double p = std::fmod(std::fmod(fit.phase[k] + 0.5, kPhases) + kPhases, kPhases);
        phi = p / kPhases;
        state = state_of(mode_of(state), std::min(kPhases - 1, int(std::floor(p))));
      }
      fill(d, state, life.path[k], phi);
      d.cadence =
          cadence.push(life.first_frame + std::int64_t(k), d.mode != Mode::Stand, d.phi, fps_);
      out[size_t(life.first_frame - first + std::int64_t(k))].tracks.push_back(d);
    }
  }
  return out;
}

} // namespace locomotion
