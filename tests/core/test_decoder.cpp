// SPDX-License-Identifier: LGPL-2.1-or-later
// The stream decoder (fixed lag, whole sequence, track lives, validation, poses) and its JSON Lines
// writer.
#include "locomotion/decoder.hpp"

#include "locomotion/camera.hpp"
#include "locomotion/decoded_json.hpp"
#include "locomotion/hfsm.hpp"
#include "locomotion/model.hpp"
#include "locomotion/speed_prior.hpp"
#include "locomotion/states.hpp"
#include "locomotion/synth_truth.hpp"
#include "locomotion/viterbi.hpp"

#include "../common/test_model.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <new>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

// Counts allocations, to check that a warm stream allocates nothing per frame.
static std::atomic<long> g_allocations{0};

void *operator new(std::size_t size)
{
  ++g_allocations;
  if (void *p = std::malloc(size ? size : 1))
    return p;
  throw std::bad_alloc();
}
// GCC pairs the free() below with the std::allocator calls it inlines here and warns of a
// mismatch that is not one: this operator new is malloc.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void *p) noexcept
{
  std::free(p);
}
void operator delete(void *p, std::size_t) noexcept
{
  std::free(p);
}
#pragma GCC diagnostic pop

using namespace locomotion;
namespace fs = std::filesystem;

namespace
{

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kFps = 25.0;

using loco_test_model::test_camera;

// Track `id` at `frame`, moving along +X at `speed` from `start` (m). The ground also drifts by
// 1 cm per frame along +Y so every frame's position is distinct, even standing. No flow: the
// decoder only has the speed prior.
TrackObservation person(int id, std::int64_t frame, double speed,
                        Eigen::Vector2d start = Eigen::Vector2d(0, 8))
{
  TrackObservation t;
  t.id = id;
  t.speed = speed;
  t.heading = 0;
  t.velocity = {speed, 0};
  t.ground = start + Eigen::Vector2d(speed / kFps * double(frame), 0.01 * double(frame));
  t.height = 1.75;
  t.bbox = cv::Rect(20 * id, 30 + int(frame), 40, 90);
  return t;
}

Hfsm test_hfsm(const LocomotionModel &model, const DecoderParams &params)
{
  return Hfsm(model.cycle_duration(Mode::Walk), model.cycle_duration(Mode::Run), kFps, params.hfsm);
}

std::vector<double> row(double speed, const DecoderParams &params)
{
  const std::array<double, kStates> ll =
      state_log_likelihood(nullptr, speed, SpeedPrior(params.speed), params);
  return std::vector<double>(ll.begin(), ll.end());
}

const DecodedTrack *find_track(const DecodedFrame &f, int id)
{
  for (const DecodedTrack &d : f.tracks)
    if (d.track.id == id)
      return &d;
  return nullptr;
}

void append(std::vector<DecodedFrame> &all, std::vector<DecodedFrame> more)
{
  for (DecodedFrame &f : more)
    all.push_back(std::move(f));
}

} // namespace

// With latency L nothing comes back for L pushes, then exactly one frame per push, in order;
// finish() returns the rest; every frame comes back once, with every observed track.
TEST(Decoder, FixedLagReturnsEveryFrameOnceInOrder)
{
  REQUIRE_MODEL(model);
  DecoderParams params;
  params.latency = 5;
  LocomotionDecoder decoder(model, test_camera(), kFps, params);
  const int n = 20;
  std::vector<DecodedFrame> all;
  for (int f = 0; f < n; ++f) {
    const std::vector<DecodedFrame> out =
        decoder.push(f, {person(3, f, 1.4, {-2, 8}), person(7, f, 0.0, {2, 9})});
    if (f < params.latency) {
      EXPECT_TRUE(out.empty()) << "frame " << f;
      EXPECT_EQ(decoder.held(), f + 1);
    } else {
      ASSERT_EQ(out.size(), 1u) << "frame " << f;
      EXPECT_EQ(out[0].frame, f - params.latency);
      EXPECT_EQ(decoder.held(), params.latency);
    }
    append(all, out);
  }
  const std::vector<DecodedFrame> rest = decoder.finish();
  EXPECT_EQ(int(rest.size()), params.latency);
  EXPECT_EQ(decoder.held(), 0);
  append(all, rest);

  ASSERT_EQ(int(all.size()), n);
  for (int f = 0; f < n; ++f) {
    const DecodedFrame &d = all[size_t(f)];
    EXPECT_EQ(d.frame, f);
    ASSERT_EQ(d.tracks.size(), 2u) << "frame " << f;
    std::multiset<int> ids;
    for (const DecodedTrack &t : d.tracks) {
      ids.insert(t.track.id);
      const TrackObservation want =
          t.track.id == 3 ? person(3, f, 1.4, {-2, 8}) : person(7, f, 0.0, {2, 9});
      EXPECT_EQ(t.track.ground, want.ground) << "frame " << f << " id " << t.track.id;
      EXPECT_EQ(t.track.bbox, want.bbox);
      EXPECT_EQ(t.track.flow, nullptr);
    }
    EXPECT_EQ(ids, (std::multiset<int>{3, 7})) << "frame " << f;
  }
}

// Latency 0: each frame at once, decided as a one-frame-history Viterbi over the same
// likelihood rows decides (without flow, the rows are the speed prior alone).
TEST(Decoder, LatencyZeroIsTheFilteredViterbiEstimate)
{
  REQUIRE_MODEL(model);
  DecoderParams params;
  params.latency = 0;
  LocomotionDecoder decoder(model, test_camera(), kFps, params);
  ViterbiDecoder reference(test_hfsm(model, params), 1);
  // Standing, speeding up to a walk, a run, and back to standing.
  std::vector<double> speeds;
  for (int f = 0; f < 60; ++f)
    speeds.push_back(f < 10   ? 0.0
                     : f < 20 ? 0.14 * (f - 10)
                     : f < 35 ? 1.4
                     : f < 45 ? 3.5
                     : f < 50 ? 1.4
                              : 0.0);
  std::set<Mode> seen;
  for (int f = 0; f < int(speeds.size()); ++f) {
    const std::vector<DecodedFrame> out = decoder.push(f, {person(1, f, speeds[size_t(f)])});
    ASSERT_EQ(out.size(), 1u) << "frame " << f;
    EXPECT_EQ(out[0].frame, f);
    EXPECT_EQ(decoder.held(), 0);
    ASSERT_EQ(out[0].tracks.size(), 1u);
    reference.push(row(speeds[size_t(f)], params));
    const Decision want = reference.decide(0);
    const DecodedTrack &got = out[0].tracks[0];
    EXPECT_EQ(got.state, want.state) << "frame " << f;
    EXPECT_NEAR(got.phase_confidence, want.confidence, 1e-12) << "frame " << f;
    EXPECT_NEAR(got.confidence, want.group_confidence, 1e-12) << "frame " << f;
    EXPECT_EQ(got.mode, mode_of(want.state));
    EXPECT_EQ(got.phase, phase_of(want.state));
    seen.insert(got.mode);
  }
  // The profile is meant to exercise all three modes.
  EXPECT_EQ(seen, (std::set<Mode>{Mode::Walk, Mode::Run, Mode::Stand}));
  EXPECT_TRUE(decoder.finish().empty());
}

// Without flow the speed prior decides: 1.4 m/s walks, 0 stands, 3.5 m/s runs.
TEST(Decoder, SpeedPriorDecidesWithoutFlow)
{
  REQUIRE_MODEL(model);
  for (int latency : {0, 12}) {
    DecoderParams params;
    params.latency = latency;
    LocomotionDecoder decoder(model, test_camera(), kFps, params);
    std::vector<DecodedFrame> all;
    for (int f = 0; f < 40; ++f)
      append(all, decoder.push(f, {person(1, f, 1.4, {-3, 8}), person(2, f, 0.0, {0, 9}),
                                   person(3, f, 3.5, {-4, 10})}));
    append(all, decoder.finish());
    ASSERT_EQ(all.size(), 40u);
    for (const DecodedFrame &f : all) {
      const DecodedTrack *walker = find_track(f, 1), *stander = find_track(f, 2),
                         *runner = find_track(f, 3);
      ASSERT_TRUE(walker && stander && runner) << "frame " << f.frame;
      EXPECT_EQ(walker->mode, Mode::Walk) << "latency " << latency << " frame " << f.frame;
      EXPECT_EQ(stander->mode, Mode::Stand) << "latency " << latency << " frame " << f.frame;
      EXPECT_EQ(runner->mode, Mode::Run) << "latency " << latency << " frame " << f.frame;
      EXPECT_EQ(stander->state, kStandState);
      EXPECT_EQ(stander->phi, 0.0);
      EXPECT_GE(walker->confidence, 0.0);
      EXPECT_LE(walker->confidence, 1.0 + 1e-12);
    }
  }
}

// A track absent from a push has ended: its held frames are decided then, on its final best
// path (the last frames of the path ending at its last frame), and still come back with it.
TEST(Decoder, EndedTrackIsDecidedAtThePushWhereItIsAbsent)
{
  REQUIRE_MODEL(model);
  DecoderParams params;
  params.latency = 5;
  params.speed_window_s = 0; // the tracker's speed, as the reference's rows take it
  params.speed.weight = 1;   // the speed is the only evidence: five frames of it must decide
  LocomotionDecoder decoder(model, test_camera(), kFps, params);
  // Track 1 (frames 0-9) stands, then walks; track 2 walks throughout.
  auto speed1 = [](int f) { return f < 5 ? 0.0 : 1.4; };
  ViterbiDecoder reference(test_hfsm(model, params), params.latency + 1);
  std::vector<Decision> want1; // track 1's expected decision per frame
  std::vector<DecodedFrame> all;
  for (int f = 0; f < 10; ++f) {
    append(all, decoder.push(f, {person(1, f, speed1(f)), person(2, f, 1.4, {-2, 10})}));
    reference.push(row(speed1(f), params));
    if (f >= params.latency)
      want1.push_back(reference.decide(params.latency));
  }
  for (const Decision &d : reference.tail(params.latency))
    want1.push_back(d);
  ASSERT_EQ(want1.size(), 10u);
  ASSERT_EQ(all.size(), 5u);

  // Frame 10 without track 1: frame 5 comes back, with track 1 in it.
  const std::vector<DecodedFrame> out = decoder.push(10, {person(2, 10, 1.4, {-2, 10})});
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].frame, 5);
  EXPECT_NE(find_track(out[0], 1), nullptr);
  EXPECT_EQ(decoder.held(), params.latency);
  EXPECT_EQ(decoder.last_match(1), nullptr);
  append(all, out);
  for (int f = 11; f < 20; ++f)
    append(all, decoder.push(f, {person(2, f, 1.4, {-2, 10})}));
  append(all, decoder.finish());

  ASSERT_EQ(all.size(), 20u);
  for (int f = 0; f < 20; ++f) {
    const DecodedFrame &d = all[size_t(f)];
    EXPECT_EQ(d.frame, f);
    EXPECT_NE(find_track(d, 2), nullptr) << "frame " << f;
    const DecodedTrack *t1 = find_track(d, 1);
    if (f >= 10) {
      EXPECT_EQ(t1, nullptr) << "frame " << f;
      EXPECT_EQ(d.tracks.size(), 1u);
      continue;
    }
    ASSERT_NE(t1, nullptr) << "frame " << f;
    EXPECT_EQ(t1->track.ground, person(1, f, speed1(f)).ground) << "frame " << f;
    EXPECT_EQ(t1->state, want1[size_t(f)].state) << "frame " << f;
    EXPECT_NEAR(t1->phase_confidence, want1[size_t(f)].confidence, 1e-12) << "frame " << f;
    EXPECT_NEAR(t1->confidence, want1[size_t(f)].group_confidence, 1e-12) << "frame " << f;
  }
  // The profile makes the decisions say something: standing first, walking at the end.
  EXPECT_EQ(find_track(all[0], 1)->mode, Mode::Stand);
  EXPECT_EQ(find_track(all[9], 1)->mode, Mode::Walk);
}

// An id that ends and comes back is a new life; the whole sequence puts each life's tracks in
// its own frames, with its own observations.
TEST(Decoder, IdThatComesBackGetsItsOwnFramesInTheWholeSequence)
{
  REQUIRE_MODEL(model);
  DecoderParams params;
  params.latency = 3;
  params.keep_sequence = true;
  LocomotionDecoder decoder(model, test_camera(), kFps, params);
  auto present1 = [](int f) { return f <= 9 || f >= 15; };
  // Track 1's second life starts elsewhere, so positions of the two lives differ too.
  auto obs1 = [](int f) {
    return f <= 9 ? person(1, f, 1.4, {-3, 8}) : person(1, f, 0.0, {2.5, 7});
  };
  auto obs2 = [](int f) { return person(2, f, 3.5, {-4, 11}); };
  std::vector<DecodedFrame> streamed;
  for (int f = 0; f < 25; ++f) {
    std::vector<TrackObservation> tracks;
    if (present1(f))
      tracks.push_back(obs1(f));
    tracks.push_back(obs2(f));
    append(streamed, decoder.push(f, tracks));
  }
  append(streamed, decoder.finish());
  ASSERT_EQ(streamed.size(), 25u);

  const std::vector<DecodedFrame> whole = decoder.whole_sequence(false);
  ASSERT_EQ(whole.size(), 25u);
  for (int f = 0; f < 25; ++f) {
    for (const std::vector<DecodedFrame> *seq :
         std::array<const std::vector<DecodedFrame> *, 2>{&streamed, &whole}) {
      const DecodedFrame &d = (*seq)[size_t(f)];
      const char *which = seq == &whole ? "whole" : "streamed";
      EXPECT_EQ(d.frame, f) << which;
      EXPECT_EQ(d.tracks.size(), present1(f) ? 2u : 1u) << which << " frame " << f;
      const DecodedTrack *t1 = find_track(d, 1), *t2 = find_track(d, 2);
      ASSERT_NE(t2, nullptr) << which << " frame " << f;
      EXPECT_EQ(t2->track.ground, obs2(f).ground) << which << " frame " << f;
      EXPECT_EQ(t2->mode, Mode::Run) << which << " frame " << f;
      if (!present1(f)) {
        EXPECT_EQ(t1, nullptr) << which << " frame " << f;
        continue;
      }
      ASSERT_NE(t1, nullptr) << which << " frame " << f;
      EXPECT_EQ(t1->track.ground, obs1(f).ground) << which << " frame " << f;
      EXPECT_EQ(t1->track.bbox, obs1(f).bbox) << which << " frame " << f;
      // First life walks, second stands: each life was decoded on its own evidence.
      EXPECT_EQ(t1->mode, f <= 9 ? Mode::Walk : Mode::Stand) << which << " frame " << f;
    }
  }
}

// Smoothing keeps frames, tracks and modes, and gives phases consistent with phi.
TEST(Decoder, SmoothWholeSequenceKeepsTracksWithConsistentPhases)
{
  REQUIRE_MODEL(model);
  DecoderParams params;
  params.latency = 4;
  params.keep_sequence = true;
  params.speed.weight = 1; // the speed profile is the only evidence: short stretches must decide
  LocomotionDecoder decoder(model, test_camera(), kFps, params);
  auto speed1 = [](int f) { return f < 30 ? 1.4 : f < 40 ? 0.0 : 3.5; };
  const int n = 80;
  for (int f = 0; f < n; ++f) {
    std::vector<TrackObservation> tracks{person(1, f, speed1(f), {-3, 8})};
    if (f >= 10 && f < 60)
      tracks.push_back(person(4, f, 1.4, {-2, 12}));
    decoder.push(f, tracks);
  }
  decoder.finish();
  const std::vector<DecodedFrame> plain = decoder.whole_sequence(false);
  const std::vector<DecodedFrame> smooth = decoder.whole_sequence(true);
  ASSERT_EQ(plain.size(), size_t(n));
  ASSERT_EQ(smooth.size(), size_t(n));
  std::set<Mode> modes;
  for (int f = 0; f < n; ++f) {
    const DecodedFrame &p = plain[size_t(f)], &s = smooth[size_t(f)];
    EXPECT_EQ(s.frame, f);
    EXPECT_EQ(p.frame, f);
    ASSERT_EQ(s.tracks.size(), p.tracks.size()) << "frame " << f;
    ASSERT_EQ(s.tracks.size(), (f >= 10 && f < 60) ? 2u : 1u) << "frame " << f;
    for (const DecodedTrack &st : s.tracks) {
      const DecodedTrack *pt = find_track(p, st.track.id);
      ASSERT_NE(pt, nullptr) << "frame " << f << " id " << st.track.id;
      EXPECT_EQ(st.track.ground, pt->track.ground);
      EXPECT_EQ(st.mode, pt->mode) << "frame " << f << " id " << st.track.id;
      EXPECT_EQ(st.state, state_of(st.mode, st.phase));
      modes.insert(st.mode);
      for (const DecodedTrack *t : {&st, pt}) {
        if (t->mode == Mode::Stand) {
          EXPECT_EQ(t->phi, 0.0);
          EXPECT_EQ(t->phase, 0);
          continue;
        }
        EXPECT_GE(t->phi, 0.0) << "frame " << f;
        EXPECT_LT(t->phi, 1.0) << "frame " << f;
        EXPECT_EQ(t->phase, int(std::floor(kPhases * t->phi))) << "frame " << f;
      }
    }
  }
  EXPECT_EQ(modes, (std::set<Mode>{Mode::Walk, Mode::Run, Mode::Stand}));
}

// whole_sequence needs keep_sequence and a finished stream.
TEST(Decoder, WholeSequenceNeedsKeepSequenceAndFinish)
{
  REQUIRE_MODEL(model);
  DecoderParams params;
  LocomotionDecoder streaming(model, test_camera(), kFps, params);
  streaming.push(0, {person(1, 0, 1.4)});
  streaming.finish();
  EXPECT_THROW(streaming.whole_sequence(false), std::logic_error);
  params.keep_sequence = true;
  LocomotionDecoder offline(model, test_camera(), kFps, params);
  offline.push(0, {person(1, 0, 1.4)});
  EXPECT_THROW(offline.whole_sequence(false), std::logic_error);
  offline.finish();
  EXPECT_EQ(offline.whole_sequence(false).size(), 1u);
}

// reset() forgets every track and held frame: any frame number is accepted afterwards.
TEST(Decoder, ResetForgetsHeldFramesAndNumbering)
{
  REQUIRE_MODEL(model);
  DecoderParams params;
  params.latency = 6;
  params.keep_sequence = true;
  LocomotionDecoder decoder(model, test_camera(), kFps, params);
  for (int f = 0; f < 4; ++f)
    EXPECT_TRUE(decoder.push(f, {person(1, f, 1.4)}).empty());
  EXPECT_EQ(decoder.held(), 4);
  decoder.reset();
  EXPECT_EQ(decoder.held(), 0);
  EXPECT_TRUE(decoder.finish().empty());
  EXPECT_TRUE(decoder.whole_sequence(false).empty());

  // A backwards jump (a seek) and then on from there.
  EXPECT_NO_THROW(decoder.push(2, {person(5, 2, 0.0)}));
  EXPECT_NO_THROW(decoder.push(3, {person(5, 3, 0.0)}));
  EXPECT_EQ(decoder.held(), 2);
  decoder.reset();
  EXPECT_EQ(decoder.held(), 0);
  EXPECT_NO_THROW(decoder.push(1000, {person(5, 1000, 0.0)}));
  EXPECT_NO_THROW(decoder.push(1001, {person(5, 1001, 0.0)}));
  EXPECT_THROW(decoder.push(1003, {person(5, 1003, 0.0)}), std::invalid_argument);
  const std::vector<DecodedFrame> rest = decoder.finish();
  ASSERT_EQ(rest.size(), 2u);
  EXPECT_EQ(rest[0].frame, 1000);
  EXPECT_EQ(rest[1].frame, 1001);
  const std::vector<DecodedFrame> whole = decoder.whole_sequence(false);
  ASSERT_EQ(whole.size(), 2u);
  EXPECT_EQ(whole[0].frame, 1000);
  ASSERT_EQ(whole[0].tracks.size(), 1u);
  EXPECT_EQ(whole[0].tracks[0].track.id, 5);
  EXPECT_EQ(whole[0].tracks[0].track.ground, person(5, 1000, 0.0).ground);
}

TEST(Decoder, ConstructorRejectsBadSettings)
{
  REQUIRE_MODEL(model);
  DecoderParams params;
  params.latency = -1;
  EXPECT_THROW(LocomotionDecoder(model, test_camera(), kFps, params), std::invalid_argument);
  params = {};
  params.sigma = 0;
  EXPECT_THROW(LocomotionDecoder(model, test_camera(), kFps, params), std::invalid_argument);
  params = {};
  EXPECT_THROW(LocomotionDecoder(model, test_camera(), 0.0, params), std::invalid_argument);
}

// Bad frames throw std::invalid_argument and change nothing: the decoder goes on as if they had
// never been pushed (its output equals that of a decoder that only saw the good frames).
TEST(Decoder, BadInputThrowsAndLeavesTheStateUnchanged)
{
  REQUIRE_MODEL(model);
  DecoderParams params;
  params.latency = 3;
  LocomotionDecoder decoder(model, test_camera(), kFps, params);
  LocomotionDecoder clean(model, test_camera(), kFps, params);
  auto good = [](int f) {
    return std::vector<TrackObservation>{person(1, f, f < 8 ? 0.0 : 1.4, {-2, 8}),
                                         person(2, f, 3.5, {-4, 10})};
  };
  // A flow field whose sample arrays do not match its size.
  FlowField malformed;
  malformed.region = cv::Rect(0, 0, 4, 4);
  malformed.step = 1;
  malformed.cols = 4;
  malformed.rows = 4;
  malformed.vectors.resize(3);
  malformed.valid.resize(3);

  // Before the first frame: a bad first frame leaves the numbering free.
  std::vector<TrackObservation> bad = good(0);
  bad[1].ground.x() = kNaN;
  EXPECT_THROW(decoder.push(0, bad), std::invalid_argument);
  EXPECT_EQ(decoder.held(), 0);

  std::vector<DecodedFrame> got, want;
  for (int f = 0; f < 16; ++f) {
    // A different kind of bad push before every good one.
    switch (f % 6) {
    case 1: // skips a frame
      EXPECT_THROW(decoder.push(f + 1, good(f + 1)), std::invalid_argument) << "frame " << f;
      break;
    case 2: { // duplicate id
      std::vector<TrackObservation> dup = good(f);
      dup.push_back(person(1, f, 1.0, {3, 9}));
      EXPECT_THROW(decoder.push(f, dup), std::invalid_argument) << "frame " << f;
      break;
    }
    case 3: { // NaN ground on the second track
      std::vector<TrackObservation> nan_ground = good(f);
      nan_ground[1].ground.y() = kNaN;
      EXPECT_THROW(decoder.push(f, nan_ground), std::invalid_argument) << "frame " << f;
      break;
    }
    case 4: { // NaN height
      std::vector<TrackObservation> nan_height = good(f);
      nan_height[1].height = kNaN;
      EXPECT_THROW(decoder.push(f, nan_height), std::invalid_argument) << "frame " << f;
      break;
    }
    case 5: { // malformed flow on the second track
      std::vector<TrackObservation> bad_flow = good(f);
      bad_flow[1].flow = &malformed;
      EXPECT_THROW(decoder.push(f, bad_flow), std::invalid_argument) << "frame " << f;
      break;
    }
    case 0: // repeats the previous frame
      if (f > 0) {
        EXPECT_THROW(decoder.push(f - 1, good(f - 1)), std::invalid_argument) << "frame " << f;
      }
      break;
    }
    EXPECT_EQ(decoder.held(), std::min(f, params.latency)) << "frame " << f;
    std::vector<DecodedFrame> out;
    ASSERT_NO_THROW(out = decoder.push(f, good(f))) << "frame " << f;
    append(got, out);
    append(want, clean.push(f, good(f)));
  }
  append(got, decoder.finish());
  append(want, clean.finish());

  ASSERT_EQ(got.size(), 16u);
  ASSERT_EQ(want.size(), 16u);
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].frame, std::int64_t(i));
    ASSERT_EQ(got[i].tracks.size(), want[i].tracks.size()) << "frame " << i;
    for (size_t k = 0; k < got[i].tracks.size(); ++k) {
      const DecodedTrack &g = got[i].tracks[k], &w = want[i].tracks[k];
      EXPECT_EQ(g.track.id, w.track.id) << "frame " << i;
      EXPECT_EQ(g.track.ground, w.track.ground) << "frame " << i;
      EXPECT_EQ(g.state, w.state) << "frame " << i << " id " << g.track.id;
      EXPECT_EQ(g.confidence, w.confidence) << "frame " << i << " id " << g.track.id;
    }
  }
}

// The decided pose stands at the track's ground, scaled to its height, and its pixels are the
// camera's projection of its joints.
TEST(Decoder, PoseStandsAtTheGroundAndProjectsThroughTheCamera)
{
  REQUIRE_MODEL(model);
  const Camera camera = test_camera();
  for (bool keep : {false, true}) {
    DecoderParams params;
    params.latency = 2;
    params.keep_sequence = keep;
    LocomotionDecoder decoder(model, camera, kFps, params);
    std::vector<DecodedFrame> all;
    for (int f = 0; f < 30; ++f)
      append(all, decoder.push(f, {person(1, f, 1.4, {-3, 8}), person(2, f, 0.0, {1, 6}),
                                   person(3, f, 3.5, {-5, 12})}));
    append(all, decoder.finish());
    if (keep) {
      all = decoder.whole_sequence(true);
      std::vector<DecodedFrame> plain = decoder.whole_sequence(false);
      all.insert(all.end(), plain.begin(), plain.end());
    }
    std::set<Mode> modes;
    for (const DecodedFrame &f : all) {
      ASSERT_EQ(f.tracks.size(), 3u);
      for (const DecodedTrack &d : f.tracks) {
        modes.insert(d.mode);
        const Eigen::Vector3d &hips = d.joints3d[Joint::Hips];
        EXPECT_LT((hips.head<2>() - d.track.ground).norm(), 0.3)
            << "frame " << f.frame << " id " << d.track.id;
        EXPECT_GT(d.joints3d[Joint::Head].z(), 1.4) << "frame " << f.frame << " " << d.track.id;
        EXPECT_LT(d.joints3d[Joint::Head].z(), 2.0) << "frame " << f.frame << " " << d.track.id;
        for (int j = 0; j < kJointCount; ++j) {
          const cv::Point2d want = camera.project(d.joints3d.joints[size_t(j)]);
          const cv::Point2d got = d.joints2d[size_t(j)];
          ASSERT_TRUE(std::isfinite(want.x) && std::isfinite(want.y)); // all in front here
          EXPECT_NEAR(got.x, want.x, 1e-6) << "joint " << joint_name(Joint(j));
          EXPECT_NEAR(got.y, want.y, 1e-6) << "joint " << joint_name(Joint(j));
        }
      }
    }
    EXPECT_EQ(modes, (std::set<Mode>{Mode::Walk, Mode::Run, Mode::Stand}));
  }
}

// One JSON line per frame, read back by parse_truth_line.
TEST(DecodedJson, LineReadsBackAsTruth)
{
  REQUIRE_MODEL(model);
  const Camera camera = test_camera();
  DecoderParams params;
  params.latency = 0;
  LocomotionDecoder decoder(model, camera, kFps, params);
  std::vector<DecodedFrame> all;
  for (int f = 0; f < 6; ++f) {
    TrackObservation a = person(4, f, 1.4, {-1.234, 8.5});
    a.heading = 0.1234;
    a.bbox = cv::Rect(101, 57 + f, 43, 97);
    TrackObservation b = person(9, f, 0.0, {2.5, 6.25});
    append(all, decoder.push(f + 40, {a, b}));
  }
  ASSERT_EQ(all.size(), 6u);
  const DecodedFrame &frame = all.back();
  ASSERT_EQ(frame.tracks.size(), 2u);

  for (std::optional<std::int64_t> pts :
       {std::optional<std::int64_t>(1800000000), std::optional<std::int64_t>()}) {
    const std::string line = decoded_json_line(frame, pts);
    EXPECT_EQ(line.find('\n'), std::string::npos);
    const TruthFrame back = parse_truth_line(line, "test", 1);
    EXPECT_EQ(back.frame, 45);
    EXPECT_EQ(back.pts, pts);
    EXPECT_EQ(nlohmann::json::parse(line)["pts"].is_null(), !pts.has_value());
    ASSERT_EQ(back.tracks.size(), frame.tracks.size());
    for (size_t i = 0; i < back.tracks.size(); ++i) {
      const TruthTrack &t = back.tracks[i];
      const DecodedTrack &d = frame.tracks[i];
      EXPECT_EQ(t.id, d.track.id);
      EXPECT_EQ(t.bbox, d.track.bbox);
      // Rounded to the millimetre.
      EXPECT_NEAR(t.ground.x(), d.track.ground.x(), 5e-4 + 1e-12);
      EXPECT_NEAR(t.ground.y(), d.track.ground.y(), 5e-4 + 1e-12);
      EXPECT_NEAR(t.height, d.track.height, 5e-4 + 1e-12);
      EXPECT_NEAR(t.speed, d.track.speed, 5e-4 + 1e-12);
      EXPECT_NEAR(t.heading, d.track.heading, 5e-5 + 1e-12);
      EXPECT_EQ(t.mode, d.mode);
      EXPECT_EQ(t.phase, d.phase);
      EXPECT_EQ(t.state, d.state);
      EXPECT_NEAR(t.confidence, d.confidence, 5e-4 + 1e-12);
      EXPECT_NEAR(t.phi, d.phi, 5e-5 + 1e-12);
      for (int j = 0; j < kJointCount; ++j) {
        EXPECT_NEAR(t.joints2d[size_t(j)].x, d.joints2d[size_t(j)].x, 5e-3 + 1e-9);
        EXPECT_NEAR(t.joints2d[size_t(j)].y, d.joints2d[size_t(j)].y, 5e-3 + 1e-9);
      }
    }
    // The walker is 4 (first), the stander 9.
    EXPECT_NEAR(back.tracks[0].ground.x(), -1.234 + 1.4 / kFps * 5, 5e-4 + 1e-12);
    EXPECT_EQ(back.tracks[0].mode, Mode::Walk);
    EXPECT_EQ(back.tracks[1].mode, Mode::Stand);
    EXPECT_EQ(back.tracks[1].state, kStandState);
  }

  // The design's keys, in order, and joints3d in millimetres.
  const nlohmann::ordered_json j = nlohmann::ordered_json::parse(decoded_json_line(frame, 0));
  std::vector<std::string> keys;
  for (const auto &item : j.items())
    keys.push_back(item.key());
  EXPECT_EQ(keys, (std::vector<std::string>{"frame", "pts", "tracks"}));
  keys.clear();
  for (const auto &item : j["tracks"][0].items())
    keys.push_back(item.key());
  EXPECT_EQ(keys,
            (std::vector<std::string>{"id", "bbox", "ground", "height", "speed", "heading", "mode",
                                      "phase", "state", "confidence", "phase_confidence", "phi",
                                      "cadence", "joints2d", "joints3d"}));
  EXPECT_NEAR(j["tracks"][0]["cadence"].get<double>(), frame.tracks[0].cadence, 0.05 + 1e-12);
  EXPECT_NEAR(j["tracks"][0]["phase_confidence"].get<double>(), frame.tracks[0].phase_confidence,
              5e-5 + 1e-12);
  const auto &j3 = j["tracks"][0]["joints3d"];
  ASSERT_EQ(j3.size(), size_t(kJointCount));
  for (int k = 0; k < kJointCount; ++k)
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(j3[size_t(k)][size_t(c)].get<double>(),
                  frame.tracks[0].joints3d.joints[size_t(k)][c], 5e-4 + 1e-12);
}

TEST(DecodedJson, EmptyFrameHasAnEmptyTrackList)
{
  DecodedFrame frame;
  frame.frame = 7;
  const std::string line = decoded_json_line(frame, std::nullopt);
  const TruthFrame back = parse_truth_line(line, "test", 1);
  EXPECT_EQ(back.frame, 7);
  EXPECT_FALSE(back.pts.has_value());
  EXPECT_TRUE(back.tracks.empty());
  const nlohmann::json j = nlohmann::json::parse(line);
  EXPECT_TRUE(j["tracks"].is_array());
  EXPECT_TRUE(j["tracks"].empty());
}

// A joint behind the camera has NaN pixels, written as JSON null (the only way a null joint gets
// into joints2d), and read back by parse_truth_line as NaN.
TEST(DecodedJson, JointsBehindTheCameraAreNull)
{
  REQUIRE_MODEL(model);
  const Camera camera = test_camera();
  DecoderParams params;
  params.latency = 0;
  LocomotionDecoder decoder(model, camera, kFps, params);
  // 1.2 m behind the foot of a camera 4 m up that looks along +Y, tilted down 20°: the camera's
  // plane passes through y = -(4 - z) tan 20°, so the head (z ≈ 1.5, behind it from y ≈ -0.9)
  // is behind the camera and the feet (z ≈ 0, behind it from y ≈ -1.46) are in front.
  TrackObservation close = person(1, 0, 0.0, {0, -1.2});
  const std::vector<DecodedFrame> out = decoder.push(0, {close});
  ASSERT_EQ(out.size(), 1u);
  ASSERT_EQ(out[0].tracks.size(), 1u);
  const DecodedTrack &d = out[0].tracks[0];
  const nlohmann::json j = nlohmann::json::parse(decoded_json_line(out[0], 5));
  const nlohmann::json &j2 = j["tracks"][0]["joints2d"];
  const nlohmann::json &j3 = j["tracks"][0]["joints3d"];
  ASSERT_EQ(j2.size(), size_t(kJointCount));
  int nulls = 0;
  for (int k = 0; k < kJointCount; ++k) {
    const Eigen::Vector3d &w = d.joints3d.joints[size_t(k)];
    const double depth = (camera.rotation() * w).z() + camera.tvec()[2];
    const bool behind = !(depth > 0);
    const char *name = joint_name(Joint(k));
    EXPECT_EQ(j2[size_t(k)][0].is_null(), behind) << name << " depth " << depth;
    EXPECT_EQ(j2[size_t(k)][1].is_null(), behind) << name << " depth " << depth;
    EXPECT_EQ(std::isnan(d.joints2d[size_t(k)].x), behind) << name;
    nulls += behind;
    if (!behind) {
      EXPECT_NEAR(j2[size_t(k)][0].get<double>(), d.joints2d[size_t(k)].x, 5e-3 + 1e-9) << name;
      EXPECT_NEAR(j2[size_t(k)][1].get<double>(), d.joints2d[size_t(k)].y, 5e-3 + 1e-9) << name;
    }
    // The world joints stay numbers.
    for (int c = 0; c < 3; ++c)
      EXPECT_TRUE(j3[size_t(k)][size_t(c)].is_number()) << name;
  }
  EXPECT_TRUE(j2[size_t(Joint::Head)][0].is_null());
  EXPECT_TRUE(j2[size_t(Joint::LAnkle)][0].is_number());
  EXPECT_TRUE(j2[size_t(Joint::RAnkle)][0].is_number());
  EXPECT_GT(nulls, 0);
  EXPECT_LT(nulls, kJointCount);
  const TruthFrame back = parse_truth_line(decoded_json_line(out[0], 5), "test", 1);
  ASSERT_EQ(back.tracks.size(), 1u);
  EXPECT_TRUE(std::isnan(back.tracks[0].joints2d[size_t(Joint::Head)].x));
  EXPECT_NEAR(back.tracks[0].joints2d[size_t(Joint::LAnkle)].x, d.joints2d[size_t(Joint::LAnkle)].x,
              5e-3 + 1e-9);

  // NaN elsewhere becomes null too (the writer's rule for any non-finite number).
  DecodedFrame hand = out[0];
  hand.tracks[0].joints3d.joints[size_t(Joint::Head)].x() = kNaN;
  hand.tracks[0].confidence = kNaN;
  const nlohmann::json h = nlohmann::json::parse(decoded_json_line(hand, std::nullopt));
  EXPECT_TRUE(h["tracks"][0]["joints3d"][size_t(Joint::Head)][0].is_null());
  EXPECT_TRUE(h["tracks"][0]["joints3d"][size_t(Joint::Head)][1].is_number());
  EXPECT_TRUE(h["tracks"][0]["confidence"].is_null());
  EXPECT_TRUE(h["pts"].is_null());
}

// Once its tracks have been seen and the lag is full, a stream allocates nothing per frame
// (speed-only observations; the templates' own test covers match()).
TEST(LocomotionDecoder, WarmStreamAllocatesNothingPerFrame)
{
  REQUIRE_MODEL(model);
  const Camera camera = test_camera();
  DecoderParams params;
  params.latency = 5;
  LocomotionDecoder decoder(model, camera, kFps, params);
  std::vector<TrackObservation> tracks(2);
  std::vector<DecodedFrame> decided;
  auto push = [&](std::int64_t f) {
    tracks[0] = person(1, f, 1.4);
    tracks[1] = person(2, f, 0.0, Eigen::Vector2d(3, 10));
    decoder.push(f, tracks, decided);
  };
  for (std::int64_t f = 0; f < 40; ++f)
    push(f);
  const long before = g_allocations.load();
  for (std::int64_t f = 40; f < 100; ++f) {
    push(f);
    ASSERT_EQ(decided.size(), 1u);
    ASSERT_EQ(decided[0].frame, f - 5);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
}

namespace
{

// A person walking along +X at 1.4 m/s who stops at frame `stop` and stands; the tracker's
// speed follows with a filter's lag (exponential, time constant 0.5 s), as a Kalman speed does.
std::vector<TrackObservation> walk_then_stop(int frames, int stop)
{
  std::vector<TrackObservation> out;
  double x = 0, filtered = 1.4;
  for (int f = 0; f < frames; ++f) {
    const double v = f < stop ? 1.4 : 0.0;
    if (f > 0)
      x += v / kFps;
    filtered += (v - filtered) / (0.5 * kFps);
    TrackObservation t;
    t.id = 1;
    t.ground = {x, 8};
    t.velocity = {filtered, 0};
    t.speed = filtered;
    t.height = 1.75;
    t.bbox = cv::Rect(100, 100, 40, 90);
    out.push_back(t);
  }
  return out;
}

// The first frame decided as standing (or -1), with the given speed window.
int first_stand(const LocomotionModel &model, double window_s, int stop)
{
  DecoderParams params;
  params.speed_window_s = window_s;
  LocomotionDecoder decoder(model, test_camera(), kFps, params);
  std::vector<DecodedFrame> all;
  const std::vector<TrackObservation> obs = walk_then_stop(100, stop);
  for (int f = 0; f < int(obs.size()); ++f)
    append(all, decoder.push(f, {obs[size_t(f)]}));
  append(all, decoder.finish());
  for (const DecodedFrame &d : all)
    if (!d.tracks.empty() && d.tracks[0].mode == Mode::Stand && d.frame > 10)
      return int(d.frame);
  return -1;
}

} // namespace

// The speed prior reads a speed measured over a window centred on the decided frame, so a stop is
// decided when it happens, not when the tracker's filtered speed has fallen.
TEST(Decoder, CentredSpeedDecidesAStopWhenItHappens)
{
  REQUIRE_MODEL(model);
  const int stop = 50;
  const int centred = first_stand(model, DecoderParams{}.speed_window_s, stop);
  const int filtered = first_stand(model, 0.0, stop);
  ASSERT_GE(centred, 0);
  ASSERT_GE(filtered, 0);
  // Within a step of the stop (mode changes wait for a step's end): 0.3 s at 25 fps.
  EXPECT_LE(std::abs(centred - stop), 8) << "centred window: standing from frame " << centred;
  // The filtered speed takes longer to fall: the stop comes later.
  EXPECT_GT(filtered, centred) << "tracker's speed: standing from frame " << filtered;
}

// Frames where the tracker lost the person carry no evidence and are not reported, in streaming
// or whole-sequence output, while the track keeps one life across them.
TEST(Decoder, LostFramesAreNeitherDecodedNorReported)
{
  REQUIRE_MODEL(model);
  DecoderParams params;
  params.keep_sequence = true;
  LocomotionDecoder decoder(model, test_camera(), kFps, params);
  std::vector<DecodedFrame> all;
  for (int f = 0; f < 60; ++f) {
    TrackObservation t = person(1, f, 1.4);
    t.lost = f >= 20 && f < 30;
    append(all, decoder.push(f, {t, person(2, f, 0.0, {2, 9})}));
  }
  append(all, decoder.finish());
  ASSERT_EQ(all.size(), 60u);
  for (const DecodedFrame &d : all) {
    const bool lost = d.frame >= 20 && d.frame < 30;
    EXPECT_EQ(find_track(d, 1) == nullptr, lost) << "frame " << d.frame;
    EXPECT_NE(find_track(d, 2), nullptr) << "frame " << d.frame;
    if (const DecodedTrack *t = find_track(d, 1); t && d.frame > 10) {
      EXPECT_EQ(t->mode, Mode::Walk) << "frame " << d.frame;
    }
  }
  const std::vector<DecodedFrame> whole = decoder.whole_sequence(false);
  ASSERT_EQ(whole.size(), 60u);
  for (const DecodedFrame &d : whole)
    EXPECT_EQ(find_track(d, 1) == nullptr, d.frame >= 20 && d.frame < 30) << "frame " << d.frame;
}

// Standing's own template: legs that move count against standing even where no moving template
// fits well, and still legs count for it, whatever the moving templates' distances.
TEST(Decoder, StandTemplateWeighsTheLegsMotion)
{
  DecoderParams params;
  TemplateMatch m;
  m.valid_samples = m.samples = 200;
  const auto best_moving = [](const std::array<double, kStates> &ll) {
    return *std::max_element(ll.begin(), ll.begin() + 2 * kPhases);
  };
  // A walker whose gait no template fits well (D = 0.55), legs clearly moving (D_still = 0.95).
  m.distance.fill(0.55);
  m.still_distance = 0.95;
  auto ll = template_log_likelihood(&m, params);
  EXPECT_GT(best_moving(ll), ll[kStandState]);
  params.stand = StandLikelihood::Fixed; // the paper's P(o | stand) = 1 takes them for standing
  ll = template_log_likelihood(&m, params);
  EXPECT_LT(best_moving(ll), ll[kStandState]);
  EXPECT_EQ(ll[kStandState], 0.0);
  // Still legs (D_still = 0.2) against templates that expect motion (D = 0.8).
  params.stand = StandLikelihood::StillTemplate;
  m.distance.fill(0.8);
  m.still_distance = 0.2;
  ll = template_log_likelihood(&m, params);
  EXPECT_GT(ll[kStandState], best_moving(ll));
  // Too few valid samples: no evidence at all.
  m.valid_samples = params.min_samples - 1;
  ll = template_log_likelihood(&m, params);
  for (double v : ll)
    EXPECT_EQ(v, 0.0);
}

// At the default speed weight the legs decide where the speed is ambiguous: a 1.6 m/s jog whose
// legs fit the running templates best is a run, a 0.5 m/s stroll with moving legs a walk. Counted
// in full every frame (weight 1), the speed prior outvotes the same legs.
TEST(Decoder, SpeedWeightLetsTheLegsDecideAmbiguousSpeeds)
{
  const SpeedPrior full_prior = [] {
    SpeedPriorParams p = DecoderParams{}.speed;
    p.weight = 1;
    return SpeedPrior(p);
  }();
  const DecoderParams params;
  const SpeedPrior default_prior(params.speed);
  const auto best = [](const std::array<double, kStates> &ll, Mode mode) {
    if (mode == Mode::Stand)
      return ll[kStandState];
    const int first = mode == Mode::Walk ? 0 : kPhases;
    return *std::max_element(ll.begin() + first, ll.begin() + first + kPhases);
  };
  TemplateMatch m;
  m.valid_samples = m.samples = 200;

  // A jog: the running templates fit (D 0.35), the walking ones less (D 0.5).
  m.distance.fill(0.5);
  std::fill(m.distance.begin() + kPhases, m.distance.end(), 0.35);
  m.still_distance = 0.95;
  auto ll = state_log_likelihood(&m, 1.6, default_prior, params);
  EXPECT_GT(best(ll, Mode::Run), best(ll, Mode::Walk));
  ll = state_log_likelihood(&m, 1.6, full_prior, params);
  EXPECT_LT(best(ll, Mode::Run), best(ll, Mode::Walk));

  // A stroll: the walking templates fit (D 0.35), the legs move (D_still 0.7).
  m.distance.fill(0.6);
  std::fill(m.distance.begin(), m.distance.begin() + kPhases, 0.35);
  m.still_distance = 0.7;
  ll = state_log_likelihood(&m, 0.5, default_prior, params);
  EXPECT_GT(best(ll, Mode::Walk), best(ll, Mode::Stand));
  ll = state_log_likelihood(&m, 0.5, full_prior, params);
  EXPECT_LT(best(ll, Mode::Walk), best(ll, Mode::Stand));

  // Where the speed is not ambiguous it still decides: at 4 m/s the same walking legs run.
  ll = state_log_likelihood(&m, 4.0, default_prior, params);
  EXPECT_GT(best(ll, Mode::Run), best(ll, Mode::Walk));
}

// The reported confidence is the posterior of the decided mode; the state's (mode and phase)
// is phase_confidence, never larger. Without flow a walker's phase is uncertain, its mode not.
TEST(Decoder, ConfidenceIsTheModePosterior)
{
  REQUIRE_MODEL(model);
  LocomotionDecoder decoder(model, test_camera(), kFps);
  std::vector<DecodedFrame> all;
  for (int f = 0; f < 80; ++f)
    append(all, decoder.push(f, {person(1, f, 1.4)}));
  append(all, decoder.finish());
  for (const DecodedFrame &d : all) {
    ASSERT_EQ(d.tracks.size(), 1u);
    const DecodedTrack &t = d.tracks[0];
    EXPECT_GE(t.confidence + 1e-12, t.phase_confidence) << "frame " << d.frame;
    if (d.frame >= 25) {
      EXPECT_EQ(t.mode, Mode::Walk) << "frame " << d.frame;
      EXPECT_GT(t.confidence, 0.9) << "frame " << d.frame;
      EXPECT_LT(t.phase_confidence, 0.5) << "frame " << d.frame;
    }
  }
}

// The silhouette counts in full walking straight toward or away from the camera and not at all
// side-on (cos² of the angle between heading and line of sight).
TEST(Decoder, SilhouetteWeightFollowsTheLineOfSight)
{
  const Camera cam = test_camera(); // at the origin, looking along +Y
  const Eigen::Vector2d ahead(0, 8);
  EXPECT_NEAR(silhouette_weight(cam, ahead, -M_PI / 2, 2.0), 2.0, 1e-9); // toward
  EXPECT_NEAR(silhouette_weight(cam, ahead, M_PI / 2, 2.0), 2.0, 1e-9);  // away
  EXPECT_NEAR(silhouette_weight(cam, ahead, 0, 2.0), 0.0, 1e-9);         // across
  EXPECT_NEAR(silhouette_weight(cam, ahead, M_PI / 4, 2.0), 1.0, 1e-9);
  EXPECT_DOUBLE_EQ(silhouette_weight(cam, ahead, -M_PI / 2, 0.0), 0.0);
  // Off to the side the line of sight turns with the person's position.
  EXPECT_NEAR(silhouette_weight(cam, Eigen::Vector2d(8, 8), M_PI / 4, 1.0), 1.0, 1e-9);
}

// The silhouette term moves belief between a mode's phases, not between modes: per mode the
// mean of its likelihood ratio over the 16 phases is 1, the best-fitting phase gains, standing
// is untouched; without distances, or with too few samples, nothing is added.
TEST(Decoder, SilhouetteTermSaysWhichPhaseNotWhichMode)
{
  DecoderParams params;
  TemplateMatch m;
  m.silhouette_samples = 500;
  for (int q = 0; q < kCycleStates; ++q)
    m.silhouette[size_t(q)] = 0.3 + 0.02 * std::abs(phase_of(q) - 5);
  m.silhouette[20] = kNaN; // a running state without a distance
  std::array<double, kStates> ll{};
  add_silhouette_log_likelihood(ll, m, 1.0, params);
  for (Mode mode : {Mode::Walk, Mode::Run}) {
    double mean = 0;
    for (int p = 0; p < kPhases; ++p)
      mean += std::exp(ll[size_t(state_of(mode, p))]) / kPhases;
    EXPECT_NEAR(mean, 1.0, 1e-9) << mode_name(mode);
    EXPECT_GT(ll[size_t(state_of(mode, 5))], 0.0);
    for (int p = 0; p < kPhases; ++p)
      if (p != 5) {
        EXPECT_LT(ll[size_t(state_of(mode, p))], ll[size_t(state_of(mode, 5))]);
      }
  }
  EXPECT_LT(ll[20], ll[21]) << "no distance counts as the worst fit";
  EXPECT_DOUBLE_EQ(ll[size_t(kStandState)], 0.0);

  std::array<double, kStates> none{};
  add_silhouette_log_likelihood(none, m, 0.0, params);
  m.silhouette_samples = params.min_samples - 1;
  add_silhouette_log_likelihood(none, m, 1.0, params);
  for (double v : none)
    EXPECT_DOUBLE_EQ(v, 0.0);
}

// heading-search: a person whose legs move as the templates turned 20° from the tracker's heading
// are drawn is fitted exactly with the search and not without it; when they turn to the tracker's
// heading, a choice made afresh each frame follows at once, one averaged over a second does not
// yet; out-of-range settings are refused.
TEST(Decoder, HeadingSearchFitsAPersonTheTrackerSeesTurned)
{
  REQUIRE_MODEL(model);
  const Camera cam = test_camera();
  TrackObservation t;
  t.id = 1;
  t.ground = Eigen::Vector2d(0.3, 8.0);
  t.velocity = Eigen::Vector2d(0.0, -1.3); // toward the camera, as the tracker has it
  t.speed = 1.3;
  t.heading = -M_PI / 2;
  t.height = 1.75;
  t.bbox = cv::Rect(260, 200, 60, 150);
  const int state = 5;
  TemplatePlacement truth;
  truth.ground = t.ground;
  truth.velocity = t.velocity;
  truth.heading = t.heading + 20.0 * M_PI / 180.0; // where the person really walks
  truth.height = t.height;
  MotionTemplates render(model, kFps);
  FlowField observed;
  render.render(cam, truth, state, cv::Rect(160, 120, 320, 330), 2, observed);
  t.flow = &observed;

  for (const double search : {0.0, 20.0}) {
    DecoderParams params;
    params.heading_search_deg = search;
    LocomotionDecoder decoder(model, cam, kFps, params);
    decoder.push(0, {t});
    const TemplateMatch *m = decoder.last_match(1);
    ASSERT_NE(m, nullptr);
    if (search > 0) {
      EXPECT_EQ(m->best(), state);
      EXPECT_NEAR(m->distance[size_t(state)], 0.0, 1e-9);
    } else {
      EXPECT_GT(m->distance[size_t(state)], 0.05);
    }
  }
  const FlowField turned = observed;
  TemplatePlacement straight = truth;
  straight.heading = t.heading;
  FlowField ahead;
  render.render(cam, straight, state, cv::Rect(160, 120, 320, 330), 2, ahead);
  for (const double time_s : {0.0, 1.0}) {
    DecoderParams params;
    params.heading_search_deg = 20.0;
    params.heading_search_time_s = time_s;
    LocomotionDecoder decoder(model, cam, kFps, params);
    t.flow = &turned;
    for (int i = 0; i < 10; ++i)
      decoder.push(i, {t});
    t.flow = &ahead;
    decoder.push(10, {t});
    const TemplateMatch *m = decoder.last_match(1);
    ASSERT_NE(m, nullptr);
    if (time_s == 0.0)
      EXPECT_NEAR(m->distance[size_t(state)], 0.0, 1e-9) << "the tracker's heading, at once";
    else
      EXPECT_GT(m->distance[size_t(state)], 0.05) << "still the turned heading's average";
  }
  for (const double bad : {-1.0, 91.0, kNaN}) {
    DecoderParams params;
    params.heading_search_deg = bad;
    EXPECT_THROW(LocomotionDecoder(model, cam, kFps, params), std::invalid_argument) << bad;
  }
  for (const double bad : {-0.1, std::numeric_limits<double>::infinity(), kNaN}) {
    DecoderParams params;
    params.heading_search_time_s = bad;
    EXPECT_THROW(LocomotionDecoder(model, cam, kFps, params), std::invalid_argument) << bad;
  }
}
