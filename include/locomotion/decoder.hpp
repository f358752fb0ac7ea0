// SPDX-License-Identifier: LGPL-2.1-or-later
// Tracking as recognition for a whole stream: per track, motion-template observations decoded by
// Viterbi in the HFSM, with fixed-lag decisions for streaming and whole-sequence decoding at the
// end (the paper's Sec. 2.2-2.4).
#pragma once

#include "locomotion/cadence.hpp"
#include "locomotion/camera.hpp"
#include "locomotion/flow.hpp"
#include "locomotion/hfsm.hpp"
#include "locomotion/model.hpp"
#include "locomotion/motion_template.hpp"
#include "locomotion/speed_prior.hpp"
#include "locomotion/viterbi.hpp"

#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <vector>

namespace locomotion
{

// How standing is scored against the observed flow.
enum class StandLikelihood {
  // The paper's P(o | stand) = 1: σ alone balances standing against moving.
  Fixed,
  // Standing has its own template, the still person: P(o | stand) = N(D_still; 0, σ) with D_still
  // the distance of the observed flow to zero flow over the same legs' box (Ratio: Σ|v| /
  // Σ(|v| + ε)). Legs that move a lot say "not standing" even where no walking or running
  // template fits well (another person's gait, a poor flow field), and still legs say
  // "standing" whatever σ is.
  StillTemplate,
};

// Settings of the stream decoder.
struct DecoderParams {
  // σ of the Gaussian template likelihood P(o | state) = N(D; 0, σ). Chosen with the other
  // defaults (stand, speed_window_s) on the scenes of bench/tuning/ and the real development
  // half of vtest.avi (frames 0-399; never on bench/scenes or the test scenes), by
  // bench/tune-decoder.sh: mode accuracy on other_subject_10fps, tracking_tune, transitions_tune,
  // walk_run_tune and vtest's walk/stand balanced accuracy: σ 0.2: 96.7, 95.1, 93.2, 98.6 %,
  // 0.951; σ 0.3: 96.0, 95.1, 93.9, 100 %, 0.946; σ 0.45: 92.1, 94.9, 93.9, 100 %, 0.932.
  // At σ 0.3 without the still template (Fixed): 82.8, 95.4, 95.2, 100 %, 0.866; with the
  // tracker's speed instead of the centred one: 89.4, 90.1, 85.0, 94.3 %, 0.942. (Those runs
  // decided with the lag shortened by the speed window, before the look-ahead of decide().)
  double sigma = 0.3;
  StandLikelihood stand = StandLikelihood::StillTemplate;
  int latency = 12;
  // Width (s) of the window, centred on the decided frame, over which the person's speed is
  // measured from their ground positions (a least-squares line), for the speed prior. A filtered
  // (Kalman) speed lags by about half a second, so stops and starts were decided late; a centred
  // window does not lag. Its half width is capped by `latency` (frames after the decided one
  // must have arrived); with latency 0, or a window under two frames, the tracker's speed is used.
  double speed_window_s = 0.6;
  // Keep every frame's back-pointers, for whole-sequence decoding at the end (offline output).
  bool keep_sequence = false;
  // Fewer valid Ω samples than this and the templates say nothing (occlusion, no flow): every
  // walk/run state gets the standing likelihood, so only the prior and the speed decide.
  int min_samples = 12;
  HfsmParams hfsm;
  // The speed prior, with the spread of a still person's tracked speed widened to 0.3 m/s: a
  // Kalman-filtered speed takes about half a second to fall to zero when someone stops, and a
  // narrower spread held the decoder in walking that long (tuning scenes, see sigma).
  // Its weight is 0.1: the speed of one window is nearly the same number in the next 15 frames
  // (0.6 s at 25 fps), and counted in full each frame it outvoted the legs, so that a 1.6 m/s jog
  // was a walk and a 0.5 m/s stroll a stand. bench/tune-decoder.sh with speed-weight 1, 0.5,
  // 0.25, 0.1, 0: mode accuracy on speeds_tune 56.1, 82.7, 85.4, 98.9, 98.3 %; tracking_tune
  // 95.5, 95.9, 96.1, 96.1, 93.3 %; transitions_tune 94.2, 92.9, 98.1, 98.1, 98.1 %;
  // other_subject_10fps 97.8, 100, 100, 100, 93.3 %; walk_run_tune 100, 98.6, 98.6, 98.6, 98.6 %;
  // vtest 0-399 walk/stand balanced accuracy 0.952, 0.963, 0.968, 0.956, 0.971.
  // Weight of the silhouette term (add_silhouette_log_likelihood) for a person walking along
  // the camera's line of sight; it falls with cos² of the angle between the heading and the line
  // of sight, to nothing side-on, where the flow says more. 0: off (no mask is read). Off by
  // default: it helps the model's own walkers and not others. Phases within ±2 at weight 0, 1,
  // 2 on bench/tuning/toward_away_tune (CMU walkers of the model) 73.5, 84.4, 85.5 %; on
  // toward_away_other_tune (Xia walkers, not in the model) 70.5, 76.9, 65.1 %; on the
  // benchmark toward_away_640 (other people, never tuned on) 57.6, 54.4, 49.9 %.
  double silhouette_weight = 0;
  // The templates are also drawn turned this far (degrees) either way from the tracker's
  // heading, and the heading whose best template fits the flow best (averaged over
  // heading_search_time_s) gives that frame's evidence: a tracker's heading comes from its
  // filtered velocity and is off by 8-12° on average (a 90th percentile of 23-40°) for people
  // walking along the line of sight (bench/tuning/toward_away_*), where the depth of their feet
  // is measured worst. 0: the tracker's heading only (one match instead of three). 20 by
  // default: bench/tune-decoder.sh at 0, 10, 20, 30° (the heading chosen each frame,
  // heading_search_time_s 0), phases within ±1: tracking_tune 83.6, 88.5, 89.7, 88.1 %
  // (half-cycle errors 31, 13, 11, 15); speeds_tune 80.2, 80.2, 83.2, 75.8 %;
  // other_subject_10fps 76.3, 88.9, 88.1, 74.8 %; small_far_tune 19.5, 48.8, 40.9, 12.5 %;
  // within ±2 toward_away_tune 73.5, 77.1, 79.4, 77.5 % and toward_away_other_tune 70.5, 69.1,
  // 76.1, 72.5 %; vtest 0-399 walk/stand balanced accuracy 0.956, 0.946, 0.956, 0.956.
  double heading_search_deg = 20;
  // Each heading's best distance is averaged over about this long (an exponential average of
  // that time constant, in seconds) and the frame's evidence is taken at the lowest average.
  // Chosen afresh each frame (0), the heading follows the noise of the fits, and with it the
  // phase: on tests/scenes/walk_stand_run.json (a walker 20° off the line of sight, going away)
  // the decoded phase stood still for 40 frames. bench/tune-decoder.sh, heading-search=20 at
  // 0, 0.05, 0.1, 0.2, 0.3 s: phases within ±1 on tracking_tune 89.7, 88.8, 87.9, 90.0, 89.5 %;
  // speeds_tune 83.2, 88.5, 88.3, 88.1, 87.4 %; other_subject_10fps 88.1, 83.7, 83.7, 80.7,
  // 82.2 %; small_far_tune 40.9, 41.9, 36.7, 33.0, 25.6 %; within ±2 toward_away_tune 79.4,
  // 80.9, 81.5, 77.5, 74.9 % and toward_away_other_tune 76.1, 73.0, 77.1, 74.4, 72.8 %;
  // half-cycle errors over those six scenes 45, 22, 23, 21, 21; vtest 0-399 walk/stand
  // balanced accuracy 0.956 at each. Two other choices lost phases on every one of those six
  // scenes against the plain best fit: keeping the tracker's heading unless a turned one fits
  // better by a margin (5, 10, 20 % of the distance), and weighing the three headings'
  // likelihoods together (equal priors).
  double heading_search_time_s = 0.1;
  SpeedPriorParams speed = [] {
    SpeedPriorParams p;
    p.tracker_noise_sd = 0.3;
    p.weight = 0.1;
    return p;
  }();
  TemplateParams templates;
  // Facing of people who do not move over the ground (treadmill footage, decoded with the
  // speed prior off). Their tracked heading is the direction of a velocity that is only noise,
  // and templates drawn facing the wrong way fit the legs half a cycle off (the swinging leg
  // read as the one in stance). So, with the speed prior off, a track slower than
  // facing_search_speed (m/s) is matched facing each of facing_directions headings around the
  // circle; each direction's best distance is averaged over about facing_time_s, and the track
  // is decoded and reported facing the direction of the smallest average, which it leaves only
  // for one better by facing_switch_margin (a share). facing_search_speed 0: never searched.
  // 16 directions, not 8: a person seen 20-25 degrees off side-on fits the templates of the
  // mirrored facing (towards the camera instead of away) with the legs swapped nearly as well
  // as the true one, and on a 45-degree grid the mirror was nearer (bench/tuning/
  // treadmill_angle_tune.json, heading 115 degrees: phases within ±1 0 % with 8, 100 % with 16;
  // treadmill_tune.json, side-on: 99.5 % with either).
  double facing_search_speed = 0.3;
  int facing_directions = 16;
  double facing_time_s = 1.0;
  double facing_switch_margin = 0.05;
};

// What the decoder is told of one track in one frame.
struct TrackObservation {
  int id = 0;
  cv::Rect bbox;                                      // px
  Eigen::Vector2d ground = Eigen::Vector2d::Zero();   // feet on the ground (m)
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero(); // m/s
  double height = 1.7;                                // stature (m)
  double speed = 0;                                   // m/s
  double heading = 0;                                 // radians from +X towards +Y
  cv::Point2d foot_px{NAN, NAN};                      // the feet as the tracker sees them
  const FlowField *flow = nullptr; // observed flow of the track this frame, or none
  // The frame's foreground (bgsub's mask), or none: read only with a silhouette weight.
  const ForegroundMask *mask = nullptr;
  // The tracker did not see the person this frame (its position is a prediction): the frame
  // carries no evidence (the chain's prior moves the phase on), and it is not reported, so a
  // coasting track is neither decoded nor drawn as a person.
  bool lost = false;
};

// The decision for one track in one frame, with the pose of the decided state.
struct DecodedTrack {
  TrackObservation track; // as observed (flow is cleared)
  int state = kStandState;
  Mode mode = Mode::Stand;
  int phase = 0;
  double phi = 0;              // continuous phase in [0, 1) (0 standing)
  double confidence = 0;       // posterior of the decided mode at its frame (any phase)
  double phase_confidence = 0; // posterior of the decided state (mode and phase)
  // Steps per minute, from how fast the decided phase moved over the last 2 s (CadenceMeter);
  // 0 standing, and in a walk or run's first half second.
  double cadence = 0;
  Pose joints3d;                                 // world metres
  std::array<cv::Point2d, kJointCount> joints2d; // pixels
};

// One frame's decisions, in stream order.
struct DecodedFrame {
  std::int64_t frame = 0;
  std::vector<DecodedTrack> tracks;
};

// Log-likelihoods log P(o | q) of the 33 states from one frame's template distances (all 0, no
// evidence, without a match or with fewer than min_samples valid samples).
std::array<double, kStates> template_log_likelihood(const TemplateMatch *match,
                                                    const DecoderParams &params);

// The weight of the silhouette term for a person at `ground` (m) heading `heading` seen from
// `camera`: weight × cos² of the angle between the heading and the line of sight on the ground
// (camera centre to person), so `weight` walking toward or away from the camera, 0 side-on.
double silhouette_weight(const Camera &camera, const Eigen::Vector2d &ground, double heading,
                         double weight);

// Adds the silhouette term to the walk/run states' log-likelihoods: a Gaussian in the silhouette
// distance with the flow's σ, counted `weight` times, −weight · D² / (2σ²), less the log of its
// mean over the mode's 16 phases. It says which phase more than which mode: for a belief spread
// over a mode's phases the mode's likelihood is unchanged, and the balance of walking, running
// and standing stays with the flow, the still template and the speed. Nothing without
// silhouette distances or with fewer than min_samples samples.
void add_silhouette_log_likelihood(std::array<double, kStates> &ll, const TemplateMatch &match,
                                   double weight, const DecoderParams &params);

// Adds log P(v | mode(q)) to every state's log-likelihood.
void add_speed_log_likelihood(std::array<double, kStates> &ll, double speed,
                              const SpeedPrior &prior);

// Log-likelihoods log P(o, v | q) of the 33 states for one observation (exposed for tests and
// tuning): template term from the distances, plus the speed prior.
std::array<double, kStates> state_log_likelihood(const TemplateMatch *match, double speed,
                                                 const SpeedPrior &prior,
                                                 const DecoderParams &params);

// Decodes every track of a stream. Push frames in order; frames come back, decided, `latency`
// frames later (all of them at finish()). A decided frame lists the tracks that were not lost in
// it.
class LocomotionDecoder
{
public:
  // Throws std::invalid_argument for a non-positive fps or σ, or a negative latency.
  LocomotionDecoder(const LocomotionModel &model, const Camera &camera, double fps,
                    const DecoderParams &params = {});

  // Adds a frame (numbers increase by one from the first push after construction or reset).
  // Tracks absent now but present before have ended: their held frames are decided on their
  // final best path. Returns the frames now decided, oldest first (at most one once the lag
  // is full, none while it fills).
  std::vector<DecodedFrame> push(std::int64_t frame, const std::vector<TrackObservation> &tracks);
  // The same into `decided` (resized to the frames now decided), reusing its storage and the
  // decoder's own: a stream allocates nothing per frame once its tracks have been seen.
  void push(std::int64_t frame, const std::vector<TrackObservation> &tracks,
            std::vector<DecodedFrame> &decided);
  // End of stream: decides and returns every held frame.
  std::vector<DecodedFrame> finish();
  // Frames held, waiting for later evidence.
  int held() const { return int(pending_.size()); }
  // Forgets every track and held frame (a flushing seek).
  void reset();

  // With keep_sequence: every frame pushed since the last reset, each track decided on the
  // best path of its whole life; call after finish(). smooth: Sec. 2.4's linear phase fit per
  // walk/run segment, with poses interpolated at the fitted phase.
  std::vector<DecodedFrame> whole_sequence(bool smooth) const;

  const LocomotionModel &model() const { return model_; }
  const Camera &camera() const { return camera_; }
  double fps() const { return fps_; }
  const DecoderParams &params() const { return params_; }
  // The template distances of the last observation of a track (for inspection), or nullptr.
  const TemplateMatch *last_match(int id) const;

private:
  // One frame of a track whose evidence waits for the frames after it (the centred speed).
  struct Sample {
    std::array<double, kStates> template_ll{}; // log P(o | q) without the speed
    Eigen::Vector2d ground = Eigen::Vector2d::Zero();
    double tracker_speed = 0;
    bool lost = false;
  };
  struct TrackState {
    ViterbiDecoder viterbi;
    std::int64_t first_frame = 0;
    TemplateMatch match;
    bool has_match = false;
    size_t life = 0; // index into lives_ (with keep_sequence)
    // The last 2h + 1 frames (h: the speed window's half width, oldest first); the newest
    // `unpushed` of them are not yet in the Viterbi.
    std::vector<Sample> recent;
    int unpushed = 0;
    ViterbiDecoder::Mark mark; // scratch of decide()
    // Facing search (see DecoderParams::facing_search_speed): each direction's averaged best
    // distance, and the direction in use (-1: none yet).
    std::vector<double> facing_cost;
    int facing = -1;
    // Heading search: each heading's averaged best distance (the tracker's, turned one way,
    // turned the other; NaN until it has one).
    std::array<double, 3> heading_cost{NAN, NAN, NAN};
  };
  struct Slot {
    DecodedTrack decided;
    bool done = false;
    bool lost = false;
  };
  struct Held {
    std::int64_t frame = 0;
    std::vector<Slot> slots;
  };
  // A track's whole life, for whole_sequence().
  struct Life {
    std::int64_t first_frame = 0;
    std::vector<TrackObservation> observed;
    std::vector<Decision> path;
  };

  void end_track(int id);
  // log P(o, v | q) of sample k of a track: its template evidence and the speed measured over
  // the samples within h of it that have come.
  std::array<double, kStates> evidence(const TrackState &ts, size_t k) const;
  // Pushes the oldest unpushed sample of a track into its Viterbi.
  void push_oldest(TrackState &ts);
  // The decision for the frame `lag` frames before the newest, looking ahead through the
  // unpushed samples too (pushed for this decision only).
  Decision decide(TrackState &ts, int lag);
  void fill(DecodedTrack &d, int state, const Decision &dec, double phi) const;
  // Whether a track's facing is searched instead of taken from its heading.
  bool searches_facing(const TrackObservation &t) const;
  // Matches the templates facing every direction, updates the track's averages, sets ts.match
  // to the chosen direction's and returns its heading.
  double match_facing(TrackState &ts, TemplatePlacement place, const FlowField &flow);
  void release_front(DecodedFrame &out);

  const LocomotionModel &model_;
  Camera camera_;
  double fps_;
  DecoderParams params_;
  Hfsm hfsm_;
  SpeedPrior prior_;
  int speed_half_window_ = 0; // h, frames
  double heading_rate_ = 1;   // the heading search's averaging weight of a new frame
  MotionTemplates templates_;
  std::map<int, TrackState> tracks_;
  // Held frames, oldest first; a vector (the oldest leaves by a short move of the rest) so that
  // a warm stream does not allocate.
  std::vector<Held> pending_;
  std::vector<Held> spare_; // released frames, their slot storage kept for the next ones
  // Every track life since the last reset, in order of appearance: an id that ends and comes
  // back starts a new life.
  std::vector<Life> lives_;
  std::vector<std::int64_t> frames_seen_;
  std::vector<int> ended_;
  // Cadence of each track whose frames are still being released.
  std::map<int, CadenceMeter> cadence_;
  // The meter a track starts with (window and minimum from fps).
  CadenceMeter new_cadence_meter() const;
  std::int64_t next_frame_ = -1;
};

} // namespace locomotion
