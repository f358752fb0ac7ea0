// SPDX-License-Identifier: LGPL-2.1-or-later
// Scene generator: scene files, motion from mocap, rendering and ground truth, checked against
// geometry (camera projection) and the physics of gait (phase origin, feet on the ground).
#include "locomotion/cycles.hpp"
#include "../common/test_data.hpp"
#include "locomotion/synth_frame.hpp"
#include "locomotion/synth_motion.hpp"
#include "locomotion/synth_scene.hpp"
#include "locomotion/synth_truth.hpp"
#include "locomotion/synth_writer.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

using namespace locomotion;
namespace fs = std::filesystem;

namespace
{

// Scene files live in the source tree and need the shared mocap; both come from meson test.
bool have_data(std::string &scenes)
{
  const char *source = std::getenv("LOCOMOTION_SOURCE_DIR");
  if (!source || loco_test_data::mocap_dir().empty())
    return false;
  scenes = (fs::path(source) / "tests" / "scenes").string();
  return true;
}

#define REQUIRE_DATA(dir)                                                                          \
  std::string dir;                                                                                 \
  if (!have_data(dir))                                                                             \
  GTEST_SKIP() << "LOCOMOTION_SOURCE_DIR (with data/mocap/cmu) must be set; run through meson "    \
                  "test"

std::vector<RenderedFrame> render_all(const SceneRenderer &r)
{
  std::vector<RenderedFrame> frames;
  for (int i = 0; i < r.frame_count(); ++i)
    frames.push_back(r.render(i));
  return frames;
}

double forward_separation(const PersonState &s)
{
  const Eigen::Vector3d d = s.world[Joint::RAnkle] - s.world[Joint::LAnkle];
  return d.x() * std::cos(s.heading) + d.y() * std::sin(s.heading);
}

std::string minimal_scene(const std::string &person_json)
{
  return R"({"camera": {"focal_length_px": 300, "camera_height_m": 3, "tilt_deg": 15},
             "resolution": [320, 240], "fps": 25, "duration": 2, "people": [)" +
         person_json + "]}";
}

} // namespace

TEST(SynthScene, RejectsBadScenesWithClearMessages)
{
  REQUIRE_DATA(scenes);
  auto message = [](const std::string &text) {
    try {
      parse_scene(text, "/tmp", "bad.json");
    } catch (const std::runtime_error &e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  const std::string typo = message(minimal_scene(
      R"({"id": 1, "start": [0, 8], "segments": [{"mode": "walk", "durration": 2}]})"));
  EXPECT_NE(typo.find("people[0].segments[0]"), std::string::npos) << typo;
  EXPECT_NE(typo.find("durration"), std::string::npos) << typo;
  const std::string mode = message(
      minimal_scene(R"({"id": 1, "start": [0, 8], "segments": [{"mode": "jog", "duration": 2}]})"));
  EXPECT_NE(mode.find("jog"), std::string::npos) << mode;
  const std::string clip = message(minimal_scene(
      R"({"id": 1, "start": [0, 8], "segments": [{"mode": "walk", "duration": 2,
          "clip": "cmu/nothing.bvh"}]})"));
  EXPECT_NE(clip.find("nothing.bvh"), std::string::npos) << clip;
  const std::string ids = message(minimal_scene(
      R"({"id": 1, "start": [0, 8], "segments": [{"mode": "stand", "duration": 2}]},
         {"id": 1, "start": [1, 8], "segments": [{"mode": "stand", "duration": 2}]})"));
  EXPECT_NE(ids.find("twice"), std::string::npos) << ids;
  EXPECT_NE(message("{not json").find("not valid JSON"), std::string::npos);
  EXPECT_THROW(load_scene(scenes + "/does-not-exist.json"), std::runtime_error);
}

TEST(SynthMotion, ClipLoopIsSeamlessAndMeasuresTheClip)
{
  REQUIRE_DATA(scenes);
  const std::string clip = loco_test_data::cmu_dir() + "/07_01_walk.bvh";
  ClipLoop loop(clip, Mode::Walk);
  ASSERT_GE(loop.cycles(), 1);
  // The loop's cadence is the clip's own: its cycles as the cycles module measures them.
  std::vector<Cycle> cycles = extract_cycles(read_bvh(clip));
  double mean = 0;
  for (const Cycle &c : cycles)
    mean += c.duration / double(cycles.size());
  EXPECT_NEAR(loop.cycle_duration(), mean, 0.03);
  // Seamless: the pose just before the end of the loop is next to the pose at its start.
  const Pose end = loop.pose(loop.length() - 1e-4), start = loop.pose(0);
  for (int j = 0; j < kJointCount; ++j)
    EXPECT_LT((end.joints[size_t(j)] - start.joints[size_t(j)]).norm(), 0.01)
        << joint_name(Joint(j));
  // Root distance grows across the seam at the walking speed.
  EXPECT_NEAR(loop.distance(3 * loop.length()), 3 * loop.speed() * loop.length(), 1e-6);
  EXPECT_GT(loop.speed(), 1.0);
  EXPECT_LT(loop.speed(), 2.0);
}

TEST(Synth, BoxesContainTheProjectedJointsAndFeetAreAtTheBottom)
{
  REQUIRE_DATA(scenes);
  const Scene scene = load_scene(scenes + "/walk_small.json");
  SceneRenderer r(scene);
  int checked = 0;
  for (const RenderedFrame &f : render_all(r))
    for (const TruthTrack &t : f.truth.tracks) {
      // Only people wholly inside the frame: a clipped box cannot contain what is outside.
      if (t.bbox.x <= 0 || t.bbox.y <= 0 || t.bbox.x + t.bbox.width >= 320 ||
          t.bbox.y + t.bbox.height >= 240)
        continue;
      ++checked;
      double lowest_foot = 0;
      for (const cv::Point2d &p : t.joints2d) {
        EXPECT_GE(p.x, t.bbox.x - 0.5);
        EXPECT_LE(p.x, t.bbox.x + t.bbox.width + 0.5);
        EXPECT_GE(p.y, t.bbox.y - 0.5);
        EXPECT_LE(p.y, t.bbox.y + t.bbox.height + 0.5);
      }
      for (Joint j : {Joint::LAnkle, Joint::RAnkle, Joint::LToe, Joint::RToe})
        lowest_foot = std::max(lowest_foot, t.joints2d[size_t(j)].y);
      // The sole is below the foot joints by the shoe's radius (4 cm) and the joint's height
      // above the floor (up to 6 cm): 12 cm of a 1.75 m body, 7% of its height in pixels.
      EXPECT_LT(t.bbox.y + t.bbox.height - lowest_foot, 0.07 * t.bbox.height) << f.truth.frame;
      // The box is as tall as a person of that height standing there (within the gait's dip).
      const double expected =
          scene.camera.pixel_height(Eigen::Vector3d(t.ground.x(), t.ground.y(), 0), t.height);
      EXPECT_NEAR(t.bbox.height / expected, 1.0, 0.1) << f.truth.frame;
    }
  EXPECT_GT(checked, 50);
  // Feet on the ground: in every frame one foot joint is within 8 cm of the floor (foot joints
  // sit above the sole), and over the walk the lowest reaches it.
  double lowest_ever = 1e9;
  for (const PersonState &s : r.states(0)) {
    double lowest = 1e9;
    for (Joint j : {Joint::LAnkle, Joint::RAnkle, Joint::LToe, Joint::RToe})
      lowest = std::min(lowest, s.world[j].z());
    EXPECT_LT(lowest, 0.08);
    EXPECT_GT(lowest, -0.05);
    lowest_ever = std::min(lowest_ever, lowest);
  }
  EXPECT_LT(std::abs(lowest_ever), 0.03);
}

TEST(Synth, PhaseAdvancesOncePerCycleFromTheLegCrossing)
{
  REQUIRE_DATA(scenes);
  const Scene scene = load_scene(scenes + "/walk_small.json");
  SceneRenderer r(scene);
  std::vector<RenderedFrame> frames = render_all(r);
  int wraps = 0, previous = -1;
  std::set<int> seen;
  for (const RenderedFrame &f : frames) {
    ASSERT_EQ(f.truth.tracks.size(), 1u) << f.truth.frame;
    const TruthTrack &t = f.truth.tracks[0];
    EXPECT_EQ(t.state, t.phase);
    EXPECT_EQ(t.phase, int(std::floor(16 * t.phi)));
    seen.insert(t.phase);
    if (previous >= 0) {
      const int step = (t.phase - previous + 16) % 16;
      EXPECT_LE(step, 1) << "phase jumps at frame " << f.truth.frame; // 27 frames per cycle
      wraps += t.phase < previous;
    }
    previous = t.phase;
  }
  EXPECT_EQ(seen.size(), 16u);
  // Cycles in 4 s at the clip's cadence (the cycles module's own measure of the clip).
  const std::string clip = scene.people[0].segments[0].clip_path;
  std::vector<Cycle> cycles = extract_cycles(read_bvh(clip));
  double duration = 0;
  for (const Cycle &c : cycles)
    duration += c.duration / double(cycles.size());
  EXPECT_NEAR(wraps, scene.duration / duration, 1.0);
  // Physics of the phase origin: where the right ankle passes the left going forward, φ ≈ 0.
  const std::vector<PersonState> &states = r.states(0);
  int crossings = 0;
  for (size_t i = 1; i < states.size(); ++i)
    if (forward_separation(states[i - 1]) < 0 && forward_separation(states[i]) >= 0) {
      ++crossings;
      const double phi = states[i].phi;
      EXPECT_LT(std::min(phi, 1.0 - phi), 0.08) << "frame " << i;
    }
  EXPECT_GE(crossings, 3);
}

TEST(Synth, ModeLabelsFollowTheSegmentsAndSpeedsMatchTheMotion)
{
  REQUIRE_DATA(scenes);
  const Scene scene = load_scene(scenes + "/walk_stand_run.json");
  SceneRenderer r(scene);
  const std::vector<PersonState> &s = r.states(0);
  const double fps = scene.fps;
  double walked = 0, stood = 0, ran = 0;
  for (size_t i = 1; i < s.size(); ++i) {
    const double t = double(i) / fps;
    const double moved = (s[i].ground - s[i - 1].ground).norm();
    const Mode expected = t < 3 ? Mode::Walk : t < 5 ? Mode::Stand : Mode::Run;
    EXPECT_EQ(s[i].mode, expected) << "t = " << t;
    // Away from the blends, measure the ground speed of each mode.
    if (t > 0.5 && t < 3)
      walked += moved;
    else if (t > 3.5 && t < 5)
      stood += moved;
    else if (t > 5.5)
      ran += moved;
  }
  EXPECT_NEAR(walked / 2.5, s[40].speed, 0.15);
  EXPECT_LT(stood, 0.01);
  EXPECT_GT(ran / 1.5, 1.5 * walked / 2.5);
  EXPECT_NEAR(ran / 1.5, s[170].speed, 0.3);
  // The truth file labels the same: state 32 while standing, 16-31 while running.
  for (int i : {40, 100, 170}) {
    RenderedFrame f = r.render(i);
    ASSERT_EQ(f.truth.tracks.size(), 1u);
    const TruthTrack &t = f.truth.tracks[0];
    EXPECT_EQ(t.state, state_of(t.mode, t.phase));
    EXPECT_EQ(t.mode, s[size_t(i)].mode);
    if (t.mode == Mode::Stand) {
      EXPECT_EQ(t.state, kStandState);
    }
  }
  // The root is continuous across segment changes: no step larger than running speed allows.
  for (size_t i = 1; i < s.size(); ++i)
    EXPECT_LT((s[i].ground - s[i - 1].ground).norm(), 5.0 / fps) << i;
}

TEST(Synth, StanceFootDoesNotSkate)
{
  REQUIRE_DATA(scenes);
  const Scene scene = load_scene(scenes + "/walk_small.json");
  SceneRenderer r(scene);
  const std::vector<PersonState> &s = r.states(0);
  // The lower foot carries the body: while walking at ~1.5 m/s it must stay nearly still.
  std::vector<double> slip;
  for (size_t i = 1; i < s.size(); ++i) {
    const bool left_low = s[i].world[Joint::LAnkle].z() < s[i].world[Joint::RAnkle].z();
    const Joint foot = left_low ? Joint::LAnkle : Joint::RAnkle;
    const Eigen::Vector3d d = s[i].world[foot] - s[i - 1].world[foot];
    slip.push_back(std::hypot(d.x(), d.y()) * scene.fps);
  }
  std::nth_element(slip.begin(), slip.begin() + long(slip.size() / 2), slip.end());
  EXPECT_LT(slip[slip.size() / 2], 0.2 * s[50].speed);
}

TEST(Synth, FartherPersonIsSmallerByTheCameraRatio)
{
  REQUIRE_DATA(scenes);
  const Scene scene = load_scene(scenes + "/depth_pair.json");
  SceneRenderer r(scene);
  RenderedFrame f = r.render(5);
  ASSERT_EQ(f.truth.tracks.size(), 2u);
  const TruthTrack &near = f.truth.tracks[0], &far = f.truth.tracks[1];
  auto expected = [&](const TruthTrack &t) {
    return scene.camera.pixel_height(Eigen::Vector3d(t.ground.x(), t.ground.y(), 0), t.height);
  };
  const double measured = double(near.bbox.height) / far.bbox.height;
  const double truth = expected(near) / expected(far);
  EXPECT_GT(truth, 1.7); // 6 m against 12 m
  EXPECT_NEAR(measured / truth, 1.0, 0.06) << near.bbox.height << " vs " << far.bbox.height;
  // Their masks are where their boxes say.
  for (const TruthTrack &t : f.truth.tracks) {
    cv::Mat1b inside = f.labels(t.bbox) == uchar(t.id);
    EXPECT_EQ(cv::countNonZero(inside), cv::countNonZero(f.labels == uchar(t.id)));
    EXPECT_GT(t.visible, 0.99);
  }
}

TEST(Synth, SameSeedGivesIdenticalOutputAndOcclusionIsMeasured)
{
  REQUIRE_DATA(scenes);
  const Scene scene = load_scene(scenes + "/crossing_small.json");
  SceneRenderer a(scene), b(scene);
  double least_visible = 1.0;
  for (int i = 0; i < a.frame_count(); ++i) {
    RenderedFrame fa = a.render(i), fb = b.render(i);
    ASSERT_EQ(truth_json_line(fa.truth), truth_json_line(fb.truth)) << i;
    ASSERT_EQ(cv::norm(fa.bgr, fb.bgr, cv::NORM_INF), 0.0) << i;
    for (const TruthTrack &t : fa.truth.tracks)
      least_visible = std::min(least_visible, t.visible);
  }
  // The paths cross, so someone is hidden in part at some point.
  EXPECT_LT(least_visible, 0.7);
  // Rendering out of order gives the same frame (nothing depends on the previous frame).
  EXPECT_EQ(truth_json_line(a.render(30).truth), truth_json_line(b.render(30).truth));
}

TEST(Synth, WritesVideoCameraTruthAndMasks)
{
  REQUIRE_DATA(scenes);
  const Scene scene = load_scene(scenes + "/crossing_small.json");
  const fs::path out = fs::temp_directory_path() / ("synth-test-" + std::to_string(::getpid()));
  RenderOptions options;
  options.masks = true;
  options.png_frames = {10};
  RenderReport report = render_scene(scene, out.string(), options);
  EXPECT_EQ(report.frames, 75);
  cv::VideoCapture video(report.video, cv::CAP_OPENCV_MJPEG);
  ASSERT_TRUE(video.isOpened());
  cv::Mat frame;
  int count = 0;
  while (video.read(frame)) {
    EXPECT_EQ(frame.size(), cv::Size(160, 120));
    ++count;
  }
  EXPECT_EQ(count, 75);
  // The video holds the rendered frames, up to JPEG loss.
  SceneRenderer renderer(scene);
  cv::VideoCapture again(report.video, cv::CAP_OPENCV_MJPEG);
  for (int i = 0; i < 75 && again.read(frame); i += 1) {
    if (i % 15 != 0)
      continue;
    cv::Mat diff;
    cv::absdiff(frame, renderer.render(i).bgr, diff);
    EXPECT_LT(cv::mean(diff)[0], 6.0) << "frame " << i;
  }
  Camera cam = Camera::load(report.camera);
  const Eigen::Vector3d p(1, 8, 1);
  EXPECT_NEAR(cv::norm(cam.project(p) - scene.camera.project(p)), 0.0, 1e-6);
  std::vector<TruthFrame> truth = read_truth(report.truth);
  ASSERT_EQ(truth.size(), 75u);
  for (size_t i = 0; i < truth.size(); ++i) {
    EXPECT_EQ(truth[i].frame, int(i));
    EXPECT_EQ(*truth[i].pts, std::llround(double(i) * 1e9 / 15));
    for (const TruthTrack &t : truth[i].tracks)
      EXPECT_EQ(t.confidence, 1.0);
  }
  EXPECT_TRUE(fs::exists(out / "masks" / "000074.png"));
  EXPECT_TRUE(fs::exists(out / "frame-000010.png"));
  // The file holds exactly the keys of the design's schema, in its order, plus the extras.
  std::ifstream in(report.truth);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("{\"frame\":0,\"pts\":0,\"tracks\":[{\"id\":1,\"bbox\":[", 0), 0u) << line;
  fs::remove_all(out);
}

TEST(SceneTool, UsageErrorsExitWith2)
{
  const char *build = std::getenv("LOCOMOTION_BUILD_DIR");
  const fs::path tool = build ? fs::path(build) / "tools" / "locomotion-scene" : fs::path();
  if (!build || !fs::exists(tool))
    GTEST_SKIP() << "LOCOMOTION_BUILD_DIR/tools/locomotion-scene not built; run through meson test";
  auto status = [&](const std::string &args) {
    const int rc = std::system((tool.string() + " " + args + " >/dev/null 2>&1").c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  };
  EXPECT_EQ(status(""), 2);
  EXPECT_EQ(status("render"), 2);
  EXPECT_EQ(status("render scene.json"), 2); // no -o
  EXPECT_EQ(status("render scene.json -o /tmp/x --bogus"), 2);
  EXPECT_EQ(status("paint scene.json -o /tmp/x"), 2);
  EXPECT_EQ(status("render /nonexistent/scene.json -o /tmp/x"), 1); // runtime error, not usage
  EXPECT_EQ(status("--help"), 0);
}

TEST(SynthMotion, StandingLoopIsSeamlessAndStill)
{
  REQUIRE_DATA(scenes);
  ClipLoop loop(loco_test_data::mocap_dir() + "/" + default_clip(Mode::Stand), Mode::Stand);
  EXPECT_EQ(loop.cycles(), 0);
  EXPECT_EQ(loop.speed(), 0.0);
  EXPECT_EQ(loop.distance(100.0), 0.0);
  EXPECT_GT(loop.length(), 15.0); // long enough that the loop is not seen as a repeat
  const Pose end = loop.pose(loop.length() - 1e-4), start = loop.pose(0);
  for (int j = 0; j < kJointCount; ++j)
    EXPECT_LT((end.joints[size_t(j)] - start.joints[size_t(j)]).norm(), 0.01)
        << joint_name(Joint(j));
}

TEST(Synth, ImageBackgroundAndCameraShake)
{
  REQUIRE_DATA(scenes);
  const fs::path dir = fs::temp_directory_path() / ("synth-bg-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  // A 640x480 image, scaled to the 320x240 frame by area averaging: flat colours stay exact.
  cv::Mat3b bg(480, 640, cv::Vec3b(20, 120, 220)); // BGR on disk
  bg(cv::Rect(0, 0, 320, 240)).setTo(cv::Vec3b(200, 10, 30));
  ASSERT_TRUE(cv::imwrite((dir / "bg.png").string(), bg));
  auto scene_text = [](double jitter) {
    return R"({"camera": {"focal_length_px": 300, "camera_height_m": 3, "tilt_deg": 15},
      "resolution": [320, 240], "fps": 10, "duration": 1, "background": {"image": "bg.png"},
      "light": {"shadow_strength": 0}, "degradations": {"jitter_px": )" +
           std::to_string(jitter) + R"(},
      "people": [{"id": 4, "start": [0, 8], "segments": [{"mode": "walk", "duration": 1}]}]})";
  };
  const Scene still = parse_scene(scene_text(0), dir.string(), "still.json");
  const Scene shaken = parse_scene(scene_text(3), dir.string(), "shaken.json");
  SceneRenderer a(still), b(shaken);
  RenderedFrame fa = a.render(7), fb = b.render(7);
  EXPECT_EQ(fa.bgr(10, 10), cv::Vec3b(200, 10, 30));
  EXPECT_EQ(fa.bgr(230, 300), cv::Vec3b(20, 120, 220));
  ASSERT_EQ(fa.truth.tracks.size(), 1u);
  ASSERT_EQ(fb.truth.tracks.size(), 1u);
  // The shake moves the truth's joints with the picture: by the same offset for every joint,
  // and the person's pixels move with them.
  const cv::Point2d shift = fb.truth.tracks[0].joints2d[0] - fa.truth.tracks[0].joints2d[0];
  EXPECT_GT(cv::norm(shift), 0.1);
  EXPECT_LE(cv::norm(shift), 3 * std::sqrt(2.0) + 1e-9);
  for (int j = 0; j < kJointCount; ++j)
    EXPECT_NEAR(cv::norm(fb.truth.tracks[0].joints2d[size_t(j)] -
                         fa.truth.tracks[0].joints2d[size_t(j)] - shift),
                0.0, 1e-6);
  const cv::Moments ma = cv::moments(fa.labels == 4, true), mb = cv::moments(fb.labels == 4, true);
  const cv::Point2d ca(ma.m10 / ma.m00, ma.m01 / ma.m00), cb(mb.m10 / mb.m00, mb.m01 / mb.m00);
  EXPECT_NEAR(cv::norm(cb - ca - shift), 0.0, 0.6);
  fs::remove_all(dir);
}

// Truth and decoder lines with values that do not fit are refused naming the file, the line and
// the key (fuzzing found a bbox of 3e85 converted to int, undefined, and type errors escaping).
TEST(SynthTruth, BadLinesNameTheLineAndTheKey)
{
  const std::string track = R"("id": 1, "bbox": [1, 2, 3, 4], "ground": [0.5, 6], "height": 1.7,
    "speed": 1.4, "heading": 0, "mode": "walk", "phase": 3, "state": 3, "confidence": 1)";
  auto line = [&](const std::string &extra) {
    return "{\"frame\": 7, \"pts\": 280000000, \"tracks\": [{" + track + extra + "}]}";
  };
  const TruthFrame good = parse_truth_line(line(""), "t.jsonl", 1);
  ASSERT_EQ(good.tracks.size(), 1u);
  EXPECT_EQ(good.tracks[0].bbox, cv::Rect(1, 2, 3, 4));
  EXPECT_EQ(good.tracks[0].phase, 3);
  auto error = [](const std::string &text) {
    try {
      parse_truth_line(text, "t.jsonl", 9);
    } catch (const std::runtime_error &e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  std::string big_bbox = line("");
  big_bbox.replace(big_bbox.find("[1, 2, 3, 4]"), 12, "[3.3e85, 2, 3, 4]");
  EXPECT_NE(error(big_bbox).find("t.jsonl:9: key \"bbox\" x must be a whole number"),
            std::string::npos)
      << error(big_bbox);
  std::string text_bbox = line("");
  text_bbox.replace(text_bbox.find("[1, 2, 3, 4]"), 12, "[\"1\", 2, 3, 4]");
  EXPECT_NE(error(text_bbox).find("\"bbox\""), std::string::npos) << error(text_bbox);
  std::string half_phase = line("");
  half_phase.replace(half_phase.find("\"phase\": 3"), 10, "\"phase\": 3.5");
  EXPECT_NE(error(half_phase).find("\"phase\""), std::string::npos) << error(half_phase);
  EXPECT_NE(error(line(", \"phi\": \"half\"")).find("\"phi\" is not a number"), std::string::npos);
  EXPECT_NE(error("{\"frame\": 1e999}").find("not valid JSON"), std::string::npos);
  EXPECT_NE(error("{\"frame\": 1, \"tracks\": [7]}").find("must be an object"), std::string::npos);
  EXPECT_NE(error("{\"frame\": 4294967296, \"tracks\": []}").find("\"frame\""), std::string::npos);
}

// A segment "in_place" (a treadmill): the phase turns as in the clip, the body stays on its spot
// (ground speed 0 in the truth), and the stance foot slides back at the clip's walking speed, as
// on a belt. Stand segments and turns cannot be in place.
TEST(Synth, InPlaceSegmentsStayOnTheirSpot)
{
  REQUIRE_DATA(scenes);
  const Scene scene =
      parse_scene(minimal_scene(R"({"id": 1, "start": [0.5, 6], "heading_deg": 30, "segments": [
          {"mode": "walk", "duration": 2, "clip": "cmu/07_01_walk.bvh", "in_place": true}]})"),
                  scenes, "treadmill.json");
  ASSERT_TRUE(scene.people[0].segments[0].in_place);
  ClipLibrary clips;
  const std::vector<PersonState> s = simulate_person(scene.people[0], scene, clips);
  const ClipLoop &loop = clips.get(scene.people[0].segments[0].clip_path, Mode::Walk);
  double turned = 0;
  std::vector<double> slip;
  for (size_t i = 1; i < s.size(); ++i) {
    ASSERT_TRUE(s[i].present);
    EXPECT_LT((s[i].ground - Eigen::Vector2d(0.5, 6)).norm(), 1e-9) << i;
    EXPECT_EQ(s[i].speed, 0) << i;
    EXPECT_EQ(s[i].mode, Mode::Walk);
    double step = s[i].phi - s[i - 1].phi;
    turned += step - std::floor(step);
    const bool left_low = s[i].world[Joint::LAnkle].z() < s[i].world[Joint::RAnkle].z();
    const Joint foot = left_low ? Joint::LAnkle : Joint::RAnkle;
    const Eigen::Vector3d d = s[i].world[foot] - s[i - 1].world[foot];
    slip.push_back(std::hypot(d.x(), d.y()) * scene.fps);
  }
  // The phase turns at the clip's cadence: 2 s hold 2 / cycle_duration cycles.
  EXPECT_NEAR(turned, (s.size() - 1) / scene.fps / loop.cycle_duration(), 0.1);
  std::nth_element(slip.begin(), slip.begin() + long(slip.size() / 2), slip.end());
  EXPECT_NEAR(slip[slip.size() / 2], loop.speed() * scene.people[0].height / loop.stature(),
              0.3 * loop.speed());

  auto message = [&](const std::string &segment) {
    try {
      parse_scene(minimal_scene(R"({"id": 1, "start": [0, 8], "segments": [)" + segment + "]}"),
                  scenes, "bad.json");
    } catch (const std::runtime_error &e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  EXPECT_NE(message(R"({"mode": "stand", "duration": 2, "in_place": true})").find("in_place"),
            std::string::npos);
  EXPECT_NE(message(R"({"mode": "walk", "duration": 2, "in_place": 1})").find("true or false"),
            std::string::npos);
  EXPECT_NE(message(R"({"mode": "run", "duration": 2, "in_place": true, "heading_deg": 90})")
                .find("cannot turn"),
            std::string::npos);
}
