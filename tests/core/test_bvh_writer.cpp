// SPDX-License-Identifier: LGPL-2.1-or-later
// BVH export: the written file, read back by this project's own BVH reader and joint map, puts
// every joint where the model's pose placed on the ground path says, through mode changes and
// turns; the frame count and time survive; bad input gives clear errors.
#include "locomotion/bvh_writer.hpp"

#include "locomotion/bvh.hpp"
#include "locomotion/skeleton.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

using namespace locomotion;

namespace
{

std::string default_model_path()
{
  const char *d = std::getenv("LOCOMOTION_SOURCE_DIR");
  if (!d)
    return "";
  const std::string path = std::string(d) + "/data/locomotion-model.json";
  return std::filesystem::exists(path) ? path : "";
}

#define REQUIRE_DEFAULT_MODEL()                                                                    \
  const std::string model_path = default_model_path();                                             \
  if (model_path.empty())                                                                          \
    GTEST_SKIP() << "LOCOMOTION_SOURCE_DIR/data/locomotion-model.json not found; run through "     \
                    "meson test";                                                                  \
  const LocomotionModel model = LocomotionModel::load(model_path)

std::string temp_path(const std::string &name)
{
  return (std::filesystem::temp_directory_path() /
          (name + "-" + std::to_string(::getpid()) + ".bvh"))
      .string();
}

// Walk with a left turn, then run on a path crossing heading ±π, then stand still: the phase
// advances as a 25 fps stream's would (walk cycle ~1.1 s, run ~0.7 s).
std::vector<BvhTrackFrame> clip_with_turn_and_mode_changes()
{
  std::vector<BvhTrackFrame> frames;
  Eigen::Vector2d ground(2.0, -1.0);
  double heading = 0.3, phi = 0.1;
  for (int i = 0; i < 120; ++i) {
    BvhTrackFrame f;
    f.mode = i < 60 ? Mode::Walk : i < 100 ? Mode::Run : Mode::Stand;
    if (i < 60)
      heading += 0.03; // walks a left turn
    else if (i < 100)
      heading += 0.04; // runs on turning left, through heading π (2.14 to 3.7 rad)
    const double speed = f.mode == Mode::Walk ? 1.4 : f.mode == Mode::Run ? 3.5 : 0.0;
    ground += speed / 25.0 * Eigen::Vector2d(std::cos(heading), std::sin(heading));
    phi += f.mode == Mode::Walk ? 1.0 / 27.5 : 1.0 / 17.5;
    f.phi = phi - std::floor(phi);
    f.ground = ground;
    f.heading = heading;
    frames.push_back(f);
  }
  return frames;
}

} // namespace

TEST(BvhWriter, RoundTripPutsEveryJointOnTheModelPoseAlongTheGroundPath)
{
  REQUIRE_DEFAULT_MODEL();
  const double height = 1.68, frame_time = 0.04;
  const auto frames = clip_with_turn_and_mode_changes();
  const std::string path = temp_path("bvh-writer-roundtrip");
  write_bvh(path, model, height, frame_time, frames);
  const BvhClip clip = read_bvh(path);
  std::filesystem::remove(path);

  ASSERT_EQ(clip.frame_count(), int(frames.size()));
  EXPECT_NEAR(clip.frame_time, frame_time, 1e-9);
  EXPECT_EQ(clip.up, Axis::PosY) << "the file is Y up";
  EXPECT_DOUBLE_EQ(clip.metres_per_unit, 1.0) << "the file is in metres";
  const JointMap map = map_joints(clip);

  // The reader turns file axes to its world by file_to_world(+Y); the writer's file axes are
  // bvh_from_world() of the project's world.
  const Eigen::Quaterniond file_to_reader = file_to_world(clip.up);
  const Eigen::Quaterniond world_to_reader = file_to_reader * bvh_from_world();
  double worst = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    const BvhTrackFrame &f = frames[i];
    const Pose body = model.pose(f.mode, f.phi, height);
    const Eigen::AngleAxisd turn(f.heading, Eigen::Vector3d::UnitZ());
    const Pose got = canonical_pose(map, world_positions(clip, int(i)));
    for (int j = 0; j < kJointCount; ++j) {
      const Eigen::Vector3d world =
          turn * body.joints[size_t(j)] + Eigen::Vector3d(f.ground.x(), f.ground.y(), 0);
      const double err = (world_to_reader * world - got.joints[size_t(j)]).norm();
      worst = std::max(worst, err);
      ASSERT_LT(err, 1e-3) << "frame " << i << " joint " << joint_name(Joint(j));
    }
  }
  RecordProperty("worst_joint_error_m", std::to_string(worst));
  std::printf("worst joint error over %zu frames: %.3g m\n", frames.size(), worst);
}

TEST(BvhWriter, FacesPlusZAtHeadingZeroAndStandsOnTheFloor)
{
  REQUIRE_DEFAULT_MODEL();
  const BvhClip clip = parse_bvh(bvh_text(model, 1.75, 0.04, {BvhTrackFrame{}}), {}, "<standing>");
  const JointMap map = map_joints(clip);
  // Positions in file axes: undo the reader's file -> world rotation.
  const Eigen::Quaterniond to_file = file_to_world(clip.up).conjugate();
  const auto w = world_positions(clip, 0);
  auto file = [&](Joint j) { return Eigen::Vector3d(to_file * w[size_t(map[size_t(j)])]); };
  const Eigen::Vector3d toe = (file(Joint::LToe) + file(Joint::RToe)) / 2;
  const Eigen::Vector3d ankle = (file(Joint::LAnkle) + file(Joint::RAnkle)) / 2;
  EXPECT_GT((toe - ankle).z(), 0.05) << "feet point along +Z";
  EXPECT_GT(file(Joint::LHip).x() - file(Joint::RHip).x(), 0.1) << "the left hip is on +X";
  EXPECT_GT(file(Joint::Head).y(), 1.4) << "the head is high up +Y";
  EXPECT_LT(std::abs(std::min(file(Joint::LAnkle).y(), file(Joint::RAnkle).y())), 0.15)
      << "the ankles are near the floor Y = 0";
}

TEST(BvhWriter, EulerCurvesHaveNoHalfTurnJumps)
{
  REQUIRE_DEFAULT_MODEL();
  const auto frames = clip_with_turn_and_mode_changes();
  const BvhClip clip = parse_bvh(bvh_text(model, 1.75, 0.04, frames), {}, "<turning>");
  // Within a mode no joint turns by more than about 40 degrees between frames 1/25 s apart; a
  // channel jumping more than that would be a switch between equivalent Euler solutions. (The
  // pose itself jumps where the mode changes: the clip's mode changes are not compared.) The root
  // yaw crosses ±180 degrees while running.
  double largest = 0;
  for (int i = 1; i < clip.frame_count(); ++i) {
    if (frames[size_t(i)].mode != frames[size_t(i) - 1].mode)
      continue;
    for (int c = 3; c < clip.channel_count; ++c) {
      const double step =
          std::abs(clip.motion[size_t(i)][size_t(c)] - clip.motion[size_t(i) - 1][size_t(c)]);
      largest = std::max(largest, step);
      ASSERT_LT(step, 40.0) << "frame " << i << " channel " << c;
    }
  }
  std::printf("largest Euler channel step within a mode: %.1f degrees\n", largest);
}

TEST(BvhWriter, RejectsBadInputClearly)
{
  REQUIRE_DEFAULT_MODEL();
  const std::vector<BvhTrackFrame> one(1);
  EXPECT_THROW(bvh_text(model, 1.75, 0.04, {}), std::invalid_argument);
  EXPECT_THROW(bvh_text(model, 1.75, 0.0, one), std::invalid_argument);
  EXPECT_THROW(bvh_text(model, 1.75, -0.04, one), std::invalid_argument);
  EXPECT_THROW(bvh_text(model, 0.0, 0.04, one), std::invalid_argument);
  EXPECT_THROW(bvh_text(model, -1.7, 0.04, one), std::invalid_argument);
  std::vector<BvhTrackFrame> bad(1);
  bad[0].heading = NAN;
  EXPECT_THROW(bvh_text(model, 1.75, 0.04, bad), std::invalid_argument);
  try {
    write_bvh("/nonexistent-folder-c6/track.bvh", model, 1.75, 0.04, one);
    FAIL() << "no exception for an unwritable path";
  } catch (const std::runtime_error &e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-folder-c6/track.bvh"), std::string::npos)
        << e.what();
  }
  try {
    bvh_text(model, 1.75, 0.04, {});
  } catch (const std::invalid_argument &e) {
    EXPECT_NE(std::string(e.what()).find("no frames"), std::string::npos) << e.what();
  }
}

TEST(BvhWriter, TrackPathsFollowThePattern)
{
  EXPECT_EQ(bvh_track_path("out/track-%u.bvh", 7), "out/track-7.bvh");
  EXPECT_EQ(bvh_track_path("%u", 12), "12");
  EXPECT_EQ(bvh_track_path("out/walk.bvh", 7), "out/walk-7.bvh") << "-ID before the extension";
  EXPECT_EQ(bvh_track_path("out/walk.v2.bvh", 3), "out/walk.v2-3.bvh") << "the last dot only";
  EXPECT_EQ(bvh_track_path("out/walk", 7), "out/walk-7") << "no extension: at the end";
  EXPECT_EQ(bvh_track_path("out.d/walk", 7), "out.d/walk-7") << "a dot in a folder is no extension";
}

namespace
{

// A decoded track at frame i: walking along +X at 1.4 m/s and 25 fps, at a measured height.
DecodedTrack decoded(int id, int i, double height, Mode mode = Mode::Walk)
{
  DecodedTrack t;
  t.track.id = id;
  t.track.ground = Eigen::Vector2d(0.056 * i, id);
  t.track.heading = 0.01 * i;
  t.track.height = height;
  t.mode = mode;
  t.phi = mode == Mode::Stand ? 0.0 : std::fmod(i / 27.5, 1.0);
  return t;
}

std::string read_text(const std::string &path)
{
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

} // namespace

// Track 3 is decoded in all 30 frames, measured a child's height; track 5 from frame 10 on,
// standing, its height measured once absurdly. Each gets one file holding exactly bvh_text of its
// own frames at the median measured height clamped to a person's, and nothing else is left in the
// folder.
TEST(BvhWriter, WritesOneFilePerTrackOfTheSequence)
{
  REQUIRE_DEFAULT_MODEL();
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("bvh-writer-tracks-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::vector<DecodedFrame> frames;
  std::vector<BvhTrackFrame> want3, want5;
  for (int i = 0; i < 30; ++i) {
    DecodedFrame d;
    d.frame = 100 + i;
    d.tracks.push_back(decoded(3, i, i % 2 ? 0.7 : 0.9));
    want3.push_back({d.tracks.back().mode, d.tracks.back().phi, d.tracks.back().track.ground,
                     d.tracks.back().track.heading});
    if (i >= 10) {
      d.tracks.push_back(decoded(5, i, i == 20 ? 9.0 : 1.6, Mode::Stand));
      want5.push_back(
          {Mode::Stand, 0.0, d.tracks.back().track.ground, d.tracks.back().track.heading});
    }
    frames.push_back(d);
  }
  const std::string pattern = (dir / "person-%u.bvh").string();
  const std::vector<BvhTrackFile> files = write_track_bvhs(pattern, model, 25.0, frames);

  ASSERT_EQ(files.size(), 2u);
  EXPECT_EQ(files[0].track_id, 3);
  EXPECT_EQ(files[0].path, (dir / "person-3.bvh").string());
  EXPECT_EQ(files[0].frames, 30u);
  EXPECT_EQ(files[1].track_id, 5);
  EXPECT_EQ(files[1].path, (dir / "person-5.bvh").string());
  EXPECT_EQ(files[1].frames, 20u);
  // Track 3's median 0.9 m is below a person's 1.0 m; track 5's is 1.6 m whatever the outlier.
  EXPECT_EQ(read_text(files[0].path), bvh_text(model, 1.0, 0.04, want3));
  EXPECT_EQ(read_text(files[1].path), bvh_text(model, 1.6, 0.04, want5));
  const BvhClip clip = read_bvh(files[1].path);
  EXPECT_EQ(clip.frame_count(), 20);
  EXPECT_NEAR(clip.frame_time, 0.04, 1e-9);
  int entries = 0;
  for ([[maybe_unused]] const auto &e : std::filesystem::directory_iterator(dir))
    ++entries;
  EXPECT_EQ(entries, 2) << "no temporary file left beside them";

  // Without %u the id goes before the extension.
  const std::vector<BvhTrackFile> plain =
      write_track_bvhs((dir / "walk.bvh").string(), model, 25.0, frames);
  ASSERT_EQ(plain.size(), 2u);
  EXPECT_EQ(plain[1].path, (dir / "walk-5.bvh").string());
  EXPECT_TRUE(std::filesystem::exists(plain[1].path));
  std::filesystem::remove_all(dir);

  EXPECT_TRUE(write_track_bvhs(pattern, model, 25.0, {}).empty()) << "no tracks, no files";
  EXPECT_THROW(write_track_bvhs(pattern, model, 0.0, frames), std::invalid_argument);
}

TEST(BvhWriter, TrackFilesThatCannotBeWrittenNameTheFile)
{
  REQUIRE_DEFAULT_MODEL();
  DecodedFrame d;
  d.tracks.push_back(decoded(4, 0, 1.75));
  try {
    write_track_bvhs("/nonexistent-folder-c6/t-%u.bvh", model, 25.0, {d});
    FAIL() << "no exception for an unwritable folder";
  } catch (const std::runtime_error &e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-folder-c6/t-4.bvh"), std::string::npos)
        << e.what();
  }
}
