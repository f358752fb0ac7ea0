// SPDX-License-Identifier: LGPL-2.1-or-later
// Gait cycles: a synthetic walker with known period and speed, then the real clips.
#include "locomotion/cycles.hpp"

#include "../common/test_data.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>
#include <sstream>

using namespace locomotion;

namespace
{

// A CMU-named skeleton in metres, Z up, whose legs swing about the hip's Y axis as
// ±amplitude·sin(2π t / period) while the root moves at `speed` along `heading_deg`.
std::string synthetic_walker(double period, double speed, double heading_deg, double seconds,
                             double fps = 100.0)
{
  struct J {
    const char *name;
    int parent;
    Eigen::Vector3d offset;
  };
  const std::vector<J> joints = {{"Hips", -1, {0, 0, 0}},
                                 {"LeftUpLeg", 0, {0, 0.1, -0.05}},
                                 {"LeftLeg", 1, {0, 0, -0.42}},
                                 {"LeftFoot", 2, {0, 0, -0.42}},
                                 {"LeftToeBase", 3, {0.12, 0, -0.06}},
                                 {"RightUpLeg", 0, {0, -0.1, -0.05}},
                                 {"RightLeg", 5, {0, 0, -0.42}},
                                 {"RightFoot", 6, {0, 0, -0.42}},
                                 {"RightToeBase", 7, {0.12, 0, -0.06}},
                                 {"Spine", 0, {0, 0, 0.25}},
                                 {"Neck", 9, {0, 0, 0.25}},
                                 {"Head", 10, {0, 0, 0.2}},
                                 {"LeftArm", 10, {0, 0.18, 0}},
                                 {"LeftForeArm", 12, {0, 0, -0.3}},
                                 {"LeftHand", 13, {0, 0, -0.25}},
                                 {"RightArm", 10, {0, -0.18, 0}},
                                 {"RightForeArm", 15, {0, 0, -0.3}},
                                 {"RightHand", 16, {0, 0, -0.25}}};
  std::ostringstream s;
  s.precision(10);
  s << "HIERARCHY\n";
  // Emit the tree depth-first; children follow their parent in the list above.
  std::function<void(int, int)> emit = [&](int j, int depth) {
    std::string pad(size_t(depth), ' ');
    s << pad << (j == 0 ? "ROOT " : "JOINT ") << joints[size_t(j)].name << "\n" << pad << "{\n";
    s << pad << " OFFSET " << joints[size_t(j)].offset.transpose() << "\n";
    s << pad
      << (j == 0 ? " CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"
                 : " CHANNELS 3 Zrotation Yrotation Xrotation\n");
    bool leaf = true;
    for (int c = 0; c < int(joints.size()); ++c)
      if (joints[size_t(c)].parent == j) {
        emit(c, depth + 1);
        leaf = false;
      }
    if (leaf)
      s << pad << " End Site\n" << pad << " {\n" << pad << "  OFFSET 0 0 0.05\n" << pad << " }\n";
    s << pad << "}\n";
  };
  emit(0, 0);
  int frames = int(seconds * fps);
  s << "MOTION\nFrames: " << frames << "\nFrame Time: " << 1.0 / fps << "\n";
  const double h = heading_deg * M_PI / 180.0, amplitude = 25.0;
  for (int f = 0; f < frames; ++f) {
    double t = f / fps;
    double swing = amplitude * std::sin(2 * M_PI * t / period);
    s << speed * t * std::cos(h) << " " << speed * t * std::sin(h) << " 0.93 " << heading_deg
      << " 0 0";
    for (int j = 1; j < int(joints.size()); ++j) {
      double pitch = 0;
      if (std::string(joints[size_t(j)].name) == "LeftUpLeg")
        pitch = swing;
      if (std::string(joints[size_t(j)].name) == "RightUpLeg")
        pitch = -swing;
      s << " 0 " << pitch << " 0";
    }
    s << "\n";
  }
  return s.str();
}

// The shipped clips (data/mocap); the skip says why when not run through meson test.
#define REQUIRE_MOCAP()                                                                            \
  const std::string mocap = loco_test_data::mocap_dir();                                           \
  if (mocap.empty())                                                                               \
  GTEST_SKIP() << "LOCOMOTION_SOURCE_DIR/data/mocap not found; run through meson test"

struct ClipCase {
  std::string file; // full path
  bool run;
};

// The plain walks and runs: every shipped CMU walk and run clip, and those of the development data
// beside the checkout when it is there (the Xia runs are stylised: angry, depressed, old).
std::vector<ClipCase> plain_clips()
{
  std::vector<ClipCase> clips;
  const std::string cmu = loco_test_data::cmu_dir();
  for (const auto &entry : std::filesystem::directory_iterator(cmu)) {
    const std::string name = entry.path().filename().string();
    const bool walk = name.find("_walk.bvh") != std::string::npos &&
                      name.find("start_walk_stop") == std::string::npos;
    const bool run = name.find("_run.bvh") != std::string::npos;
    if (walk || run)
      clips.push_back({entry.path().string(), run});
  }
  std::sort(clips.begin(), clips.end(),
            [](const ClipCase &a, const ClipCase &b) { return a.file < b.file; });
  const std::string dev = loco_test_data::shared_mocap_dir();
  if (dev.empty()) {
    std::printf("note: LOCOMOTION_SHARED_DIR/mocap is not there: the Xia and SFU clips (not "
                "shipped) were not checked\n");
    return clips;
  }
  for (const ClipCase &c : std::initializer_list<ClipCase>{{"xia/neutral_01_000.bvh", false},
                                                           {"xia/sexy_01_000.bvh", false},
                                                           {"xia/sexy_01_001.bvh", false},
                                                           {"xia/strutting_01_000.bvh", false},
                                                           {"xia/angry_13_000.bvh", true},
                                                           {"xia/depressed_13_000.bvh", true},
                                                           {"xia/old_13_000.bvh", true},
                                                           {"sfu/0005_Walking001.bvh", false}})
    clips.push_back({dev + "/" + c.file, c.run});
  return clips;
}

// Local maxima of a periodic signal that rise at least `prominence` above both neighbouring
// minima (by walking the circle to the next higher value or the next minimum).
std::vector<int> circular_peaks(const std::vector<double> &v, double prominence)
{
  const int n = int(v.size());
  std::vector<int> peaks;
  for (int i = 0; i < n; ++i) {
    double x = v[size_t(i)];
    if (!(x > v[size_t((i + n - 1) % n)] && x >= v[size_t((i + 1) % n)]))
      continue;
    bool ok = true;
    for (int dir : {-1, 1}) {
      double lowest = x;
      for (int k = 1; k < n; ++k) {
        double y = v[size_t(((i + dir * k) % n + n) % n)];
        if (y > x)
          break;
        lowest = std::min(lowest, y);
      }
      ok = ok && x - lowest >= prominence;
    }
    if (ok)
      peaks.push_back(i);
  }
  return peaks;
}

} // namespace

TEST(Cycles, SyntheticWalkerHasItsPeriodSpeedAndPhaseOrigin)
{
  const double period = 1.1, speed = 1.3;
  for (double heading : {0.0, 30.0, -135.0}) {
    SCOPED_TRACE("heading " + std::to_string(heading));
    BvhClip clip = parse_bvh(synthetic_walker(period, speed, heading, 5.0));
    std::vector<Cycle> cycles = extract_cycles(clip);
    // 5 s hold 4.5 periods: crossings every half period from 0.55 s, so 7 full cycles.
    ASSERT_EQ(cycles.size(), 7u);
    for (const Cycle &c : cycles) {
      EXPECT_NEAR(c.duration, period, 0.005);
      EXPECT_NEAR(c.speed, speed, 0.01);
      EXPECT_NEAR(c.stride_length, period * speed, 0.01);
      // A positive pitch about the hip's +Y (left) axis swings the foot backwards, so right
      // ankle − left ankle forward = 2 L sin(swing): it crosses zero going positive at
      // t = k·period (φ = 0) and going negative at t = period/2 + k·period (φ = 1/2).
      double origin = c.start_phase == 0.0 ? c.start_time : c.start_time + period / 2;
      double k = origin / period;
      EXPECT_NEAR(k, std::round(k), 0.005);
      ASSERT_EQ(c.poses.size(), 64u);
      // Body frame: hips above the origin; at φ = 1/4 the right foot is ahead of the left.
      const Pose &q = c.poses[16];
      EXPECT_NEAR(q[Joint::Hips].x(), 0.0, 1e-9);
      EXPECT_NEAR(q[Joint::Hips].y(), 0.0, 1e-9);
      EXPECT_GT(q[Joint::RAnkle].x() - q[Joint::LAnkle].x(), 0.3);
      EXPECT_GT(q[Joint::LHip].y(), 0.05) << "left is +y";
      EXPECT_NEAR(c.poses[0][Joint::RAnkle].x(), c.poses[0][Joint::LAnkle].x(), 0.01);
    }
  }
}

TEST(Cycles, StandingStillHasNoCycles)
{
  BvhClip clip = parse_bvh(synthetic_walker(1.0, 0.0, 0.0, 3.0));
  // Legs still swing but the body does not move: not a walk.
  EXPECT_TRUE(extract_cycles(clip).empty());
  BodyTrack tr = body_track(clip);
  for (Mode m : label_modes(tr, {}, Mode::Walk))
    EXPECT_EQ(m, Mode::Stand);
}

TEST(Cycles, RealClipsHavePlausibleCycles)
{
  REQUIRE_MOCAP();
  std::map<std::string, std::pair<std::vector<double>, std::vector<double>>> set_speeds;
  for (const auto &cc : plain_clips()) {
    SCOPED_TRACE(cc.file);
    BvhClip clip = read_bvh(cc.file);
    BodyTrack tr = body_track(clip);
    EXPECT_GE(tr.stature_m, 1.5);
    EXPECT_LE(tr.stature_m, 2.0);
    // Feet near the ground in the world frame: the lowest foot joint's 5th percentile.
    EXPECT_NEAR(tr.floor_z + CycleParams().foot_joint_clearance_m, 0.0, 0.08);
    std::vector<Cycle> cycles = extract_cycles(clip);
    const std::filesystem::path path(cc.file);
    const std::string set = path.parent_path().filename().string();
    if (set == "xia" && path.filename() == "angry_13_000.bvh") {
      // 1.16 s long with leg crossings only at 0.38 s and 0.85 s: no complete cycle.
      EXPECT_TRUE(cycles.empty());
      continue;
    }
    ASSERT_FALSE(cycles.empty());
    for (const Cycle &c : cycles) {
      if (cc.run) {
        // The CMU run is a real run; the Xia "runs" are stylised jogs at walking cadence.
        EXPECT_GE(c.duration, 0.55);
        EXPECT_LE(c.duration, set == "cmu" ? 0.9 : 1.1);
        set_speeds[set].second.push_back(c.speed);
      } else {
        EXPECT_GE(c.duration, 0.9);
        EXPECT_LE(c.duration, 1.45);
        EXPECT_GE(c.speed, 0.8);
        EXPECT_LE(c.speed, 1.8);
        set_speeds[set].first.push_back(c.speed);
      }
      EXPECT_NEAR(c.speed * c.duration, c.stride_length, 1e-9);
    }
  }
  auto mean = [](const std::vector<double> &v) {
    double s = 0;
    for (double x : v)
      s += x;
    return s / double(v.size());
  };
  for (const auto &[set, speeds] : set_speeds) {
    if (speeds.first.empty() || speeds.second.empty())
      continue; // SFU has no run
    EXPECT_GT(mean(speeds.second), mean(speeds.first)) << set << ": runs faster than walks";
  }
  EXPECT_EQ(set_speeds.count("cmu"), 1u);
  if (!loco_test_data::shared_mocap_dir().empty())
    EXPECT_EQ(set_speeds.count("xia"), 1u);
}

TEST(Cycles, AverageWalkKneeHasStanceAndSwingPeaksAndHipOneExtremum)
{
  REQUIRE_MOCAP();
  const int n = 64;
  std::vector<double> knee(n, 0.0), hip(n, 0.0), ankle_height_diff(n, 0.0);
  int count = 0;
  for (const auto &cc : plain_clips()) {
    if (cc.run)
      continue;
    for (const Cycle &c : extract_cycles(read_bvh(cc.file))) {
      for (int s = 0; s < n; ++s) {
        const Pose &p = c.poses[size_t(s)];
        knee[size_t(s)] += knee_flexion(p, false);
        hip[size_t(s)] += hip_flexion(p, false);
        ankle_height_diff[size_t(s)] += p[Joint::RAnkle].z() - p[Joint::LAnkle].z();
      }
      ++count;
    }
  }
  ASSERT_GE(count, 5);
  for (int s = 0; s < n; ++s) {
    knee[size_t(s)] *= 180.0 / M_PI / count;
    hip[size_t(s)] *= 180.0 / M_PI / count;
  }
  std::vector<int> peaks = circular_peaks(knee, 5.0);
  ASSERT_EQ(peaks.size(), 2u) << "right knee: stance and swing flexion peaks";
  // The swing peak is the one with the right foot in the air (above the left one).
  int swing = ankle_height_diff[size_t(peaks[0])] > ankle_height_diff[size_t(peaks[1])] ? 0 : 1;
  double swing_peak = knee[size_t(peaks[size_t(swing)])];
  double stance_peak = knee[size_t(peaks[size_t(1 - swing)])];
  EXPECT_GT(swing_peak, stance_peak + 15.0);
  EXPECT_GT(swing_peak, 50.0); // gait literature: about 60°
  EXPECT_LT(swing_peak, 80.0);
  EXPECT_GT(stance_peak, 8.0); // about 15-20°
  // The CMU skeletons' knees flex more in stance than the literature's: 35.8° for the average of
  // the shipped CMU walks alone (a clone with nothing beside it), below 35° with ../shared's Xia
  // and SFU clips in the average.
  EXPECT_LT(stance_peak, 40.0);

  EXPECT_EQ(circular_peaks(hip, 5.0).size(), 1u) << "hip flexion: one maximum";
  std::vector<double> neg(hip.size());
  for (size_t s = 0; s < hip.size(); ++s)
    neg[s] = -hip[s];
  EXPECT_EQ(circular_peaks(neg, 5.0).size(), 1u) << "hip flexion: one minimum";
  // Range of hip flexion in walking: about 40° (+25° to -15°).
  double range =
      *std::max_element(hip.begin(), hip.end()) - *std::min_element(hip.begin(), hip.end());
  EXPECT_GT(range, 30.0);
  EXPECT_LT(range, 70.0);
}

TEST(Cycles, StartWalkStopClipsHaveStandingAndWalkingParts)
{
  REQUIRE_MOCAP();
  for (const std::string file :
       {"cmu/131_01_start_walk_stop.bvh", "cmu/131_02_start_walk_stop.bvh"}) {
    SCOPED_TRACE(file);
    BvhClip clip = read_bvh(mocap + "/" + file);
    BodyTrack tr = body_track(clip);
    std::vector<Cycle> cycles = extract_cycles(clip);
    ASSERT_FALSE(cycles.empty());
    std::vector<Mode> labels = label_modes(tr, cycles, Mode::Walk);
    // Starts and ends standing, walks in between.
    EXPECT_EQ(labels.front(), Mode::Stand);
    EXPECT_EQ(labels.back(), Mode::Stand);
    // Both clips end standing still; they start standing but swaying (hips drift up to 15 cm
    // in the first second). The 131_02 walk is a slow stylised one (about 0.33 m/s).
    const size_t second = size_t(std::lround(1.0 / clip.frame_time));
    const size_t last = tr.ground.size() - 1;
    double end_speed = 0;
    for (size_t i = last - second; i <= last; ++i)
      end_speed += tr.speed[i] / double(second + 1);
    EXPECT_LT(end_speed, 0.1);
    EXPECT_LT((tr.ground[last] - tr.ground[last - second]).norm(), 0.1);
    EXPECT_LT((tr.ground[second] - tr.ground[0]).norm(), 0.15);
    double walk_speed = 0;
    for (const Cycle &c : cycles)
      walk_speed += c.speed / double(cycles.size());
    EXPECT_GT(walk_speed, 3 * end_speed);
    size_t standing = size_t(std::count(labels.begin(), labels.end(), Mode::Stand));
    EXPECT_GT(standing, labels.size() / 5);
    EXPECT_LT(standing, labels.size() * 4 / 5);
    for (const Cycle &c : cycles) {
      EXPECT_GT(c.start_time, 1.0);
      EXPECT_LT(c.end_time, clip.duration() - 1.0);
      EXPECT_GE(c.duration, 0.9);
      EXPECT_LE(c.duration, 1.4);
    }
  }
}

TEST(Cycles, UnknownSkeletonListsWhatIsMissing)
{
  BvhReadOptions o;
  o.metres_per_unit = 1.0;
  o.up = Axis::PosZ;
  BvhClip clip = parse_bvh("HIERARCHY\nROOT Pelvis\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition "
                           "Yposition Zposition\nJOINT Thing\n{\nOFFSET 0 0 1\nCHANNELS 0\nEnd "
                           "Site\n{\nOFFSET 0 0 1\n}\n}\n}\nMOTION\nFrames: 2\nFrame Time: 0.1\n"
                           "0 0 1\n0 0 1\n",
                           o, "odd.bvh");
  try {
    body_track(clip);
    FAIL() << "no exception for an unknown skeleton";
  } catch (const std::runtime_error &e) {
    std::string msg = e.what();
    for (const char *f : {"odd.bvh", "LKnee", "Head", "Pelvis, Thing"})
      EXPECT_NE(msg.find(f), std::string::npos) << msg;
  }
}
