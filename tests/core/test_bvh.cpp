// SPDX-License-Identifier: LGPL-2.1-or-later
// BVH reader and forward kinematics: hand-computed skeletons, malformed files, the real clips.
#include "locomotion/bvh.hpp"

#include "../common/test_data.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>

using namespace locomotion;

namespace
{

// A two-joint chain: root with translation, one joint 1 unit along +Y, one End Site.
std::string chain_bvh(const std::string &joint_channels, const std::string &frames, int frame_count,
                      const std::string &frame_time = "0.5")
{
  return "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n"
         "  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"
         "  JOINT Arm\n  {\n    OFFSET 0 1 0\n    CHANNELS " +
         joint_channels +
         "\n    End Site\n    {\n      OFFSET 0 1 0\n    }\n  }\n}\n"
         "MOTION\nFrames: " +
         std::to_string(frame_count) + "\nFrame Time: " + frame_time + "\n" + frames;
}

// Z up, metres: the chain is not a person, so unit and up axis are given.
BvhReadOptions zup_metres()
{
  BvhReadOptions o;
  o.metres_per_unit = 1.0;
  o.up = Axis::PosZ;
  return o;
}

void expect_near(const Eigen::Vector3d &a, const Eigen::Vector3d &b, double tol = 1e-9)
{
  EXPECT_NEAR((a - b).norm(), 0.0, tol) << "got " << a.transpose() << " expected " << b.transpose();
}

// Expects parse_bvh to throw with all the given fragments in the message.
void expect_error(const std::string &text, const std::vector<std::string> &fragments)
{
  try {
    parse_bvh(text, zup_metres(), "bad.bvh");
    FAIL() << "no exception for malformed input";
  } catch (const std::runtime_error &e) {
    std::string msg = e.what();
    for (const auto &f : fragments)
      EXPECT_NE(msg.find(f), std::string::npos) << "message '" << msg << "' lacks '" << f << "'";
  }
}

// A standing person in metres, Z up: legs 0.45 + 0.45 m, foot 0.08 m, torso 0.5 m, head 0.2 m.
std::string person_bvh(double scale, bool y_up, bool generic_names = false)
{
  auto v = [&](double x, double y, double z) {
    std::ostringstream s;
    s.precision(17);
    if (y_up) // file (x, y, z) = world (x, z, -y): Y up, still right-handed
      s << x * scale << " " << z * scale << " " << -y * scale;
    else
      s << x * scale << " " << y * scale << " " << z * scale;
    return s.str();
  };
  std::string head = generic_names ? "J5" : "Head";
  std::string foot = generic_names ? "J3" : "LeftFoot";
  return "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition "
         "Zrotation Yrotation Xrotation\n"
         " JOINT J1\n {\n  OFFSET " +
         v(0, 0.1, 0) + "\n  CHANNELS 3 Zrotation Yrotation Xrotation\n  JOINT J2\n  {\n" +
         "   OFFSET " + v(0, 0, -0.45) + "\n   CHANNELS 3 Zrotation Yrotation Xrotation\n" +
         "   JOINT " + foot + "\n   {\n    OFFSET " + v(0, 0, -0.45) +
         "\n    CHANNELS 3 Zrotation Yrotation Xrotation\n    End Site\n    {\n     OFFSET " +
         v(0.1, 0, -0.08) + "\n    }\n   }\n  }\n }\n" + " JOINT J4\n {\n  OFFSET " + v(0, 0, 0.1) +
         "\n  CHANNELS 3 Zrotation Yrotation Xrotation\n  JOINT " + head + "\n  {\n   OFFSET " +
         v(0, 0, 0.4) +
         "\n   CHANNELS 3 Zrotation Yrotation Xrotation\n   End Site\n   {\n    OFFSET " +
         v(0, 0, 0.2) + "\n   }\n  }\n }\n}\nMOTION\nFrames: 2\nFrame Time: 0.01\n" +
         v(0, 0, 0.98) + " 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n" + v(0.01, 0, 0.98) +
         " 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n";
}

} // namespace

TEST(Bvh, ParsesHierarchyChannelsAndMotion)
{
  BvhClip c = parse_bvh(chain_bvh("3 Zrotation Xrotation Yrotation",
                                  "1 2 3 0 0 0 10 20 30\n"
                                  "4 5 6 0 0 0 11 21 31\n",
                                  2),
                        zup_metres());
  ASSERT_EQ(c.joints.size(), 3u);
  EXPECT_EQ(c.joints[0].name, "Hips");
  EXPECT_EQ(c.joints[1].name, "Arm");
  EXPECT_EQ(c.joints[1].parent, 0);
  EXPECT_TRUE(c.joints[2].end_site);
  EXPECT_EQ(c.channel_count, 9);
  EXPECT_EQ(c.joints[1].first_channel, 6);
  EXPECT_EQ(c.joints[1].channels[1], Channel::Xrotation);
  EXPECT_EQ(c.frame_count(), 2);
  EXPECT_DOUBLE_EQ(c.frame_time, 0.5);
  EXPECT_DOUBLE_EQ(c.motion[1][8], 31.0);
  EXPECT_DOUBLE_EQ(c.duration(), 0.5);
}

TEST(Bvh, RotationChannelOrderIsRespected)
{
  // Arm rotated 90° about Z then 90° about X (intrinsic, in the order listed). Rz·Rx maps the
  // child offset (0,1,0) to Rz(0,0,1) = (0,0,1); Rx·Rz maps it to Rx(-1,0,0) = (-1,0,0).
  BvhClip zx =
      parse_bvh(chain_bvh("2 Zrotation Xrotation", "0 0 0 0 0 0 90 90\n", 1), zup_metres());
  BvhClip xz =
      parse_bvh(chain_bvh("2 Xrotation Zrotation", "0 0 0 0 0 0 90 90\n", 1), zup_metres());
  expect_near(world_positions(zx, 0)[2], Eigen::Vector3d(0, 1, 1));
  expect_near(world_positions(xz, 0)[2], Eigen::Vector3d(-1, 1, 0));
}

TEST(Bvh, RootTranslationAndRotationMoveTheChain)
{
  // Root at (1,2,3) turned 90° about Z: the arm (0,1,0) points along -X.
  BvhClip c = parse_bvh(chain_bvh("3 Zrotation Yrotation Xrotation", "1 2 3 90 0 0 0 0 0\n", 1),
                        zup_metres());
  auto p = world_positions(c, 0);
  expect_near(p[0], Eigen::Vector3d(1, 2, 3));
  expect_near(p[1], Eigen::Vector3d(0, 2, 3));
  expect_near(p[2], Eigen::Vector3d(-1, 2, 3));
}

TEST(Bvh, InterpolatesRotationsBySlerpAndTranslationLinearly)
{
  BvhClip c = parse_bvh(chain_bvh("3 Zrotation Yrotation Xrotation",
                                  "0 0 0 0 0 0 0 0 0\n2 0 0 0 0 0 90 0 0\n", 2, "0.5"),
                        zup_metres());
  auto p = world_positions_at(c, 0.25); // half way
  expect_near(p[0], Eigen::Vector3d(1, 0, 0));
  // The arm turned 45° about Z: its end is still 1 unit from the arm joint (a lerp of the two
  // end positions would put it at sqrt(0.5)).
  const double s = std::sqrt(0.5);
  expect_near(p[1], Eigen::Vector3d(1, 1, 0));
  expect_near(p[2], Eigen::Vector3d(1 - s, 1 + s, 0));
  // Times outside the clip clamp to its ends.
  expect_near(world_positions_at(c, 10.0)[0], Eigen::Vector3d(2, 0, 0));
  expect_near(world_positions_at(c, -1.0)[0], Eigen::Vector3d(0, 0, 0));
}

TEST(Bvh, DetectsUnitFromBodySize)
{
  for (double unit : {1.0, 0.01, 0.0254, 2.54 / 100.0 / 0.45}) {
    BvhClip c = parse_bvh(person_bvh(1.0 / unit, false));
    EXPECT_NEAR(c.metres_per_unit, unit, 1e-12) << "unit " << unit;
    // Extent from the foot's end (z = 0) to the head's end (z = 1.68).
    EXPECT_NEAR(c.extent_m, 1.68, 1e-9);
    EXPECT_NEAR(world_positions(c, 0)[0].z(), 0.98, 1e-9);
  }
}

TEST(Bvh, DetectsUpAxisAndMapsItToWorldZ)
{
  for (bool generic : {false, true}) {
    BvhClip c = parse_bvh(person_bvh(100.0, true, generic));
    EXPECT_EQ(c.up, Axis::PosY);
    EXPECT_NEAR(c.metres_per_unit, 0.01, 1e-12);
    auto p = world_positions(c, 0);
    EXPECT_NEAR(p[0].z(), 0.98, 1e-9) << "hips height";
    EXPECT_NEAR(p[6].z(), 0.98 + 0.5, 1e-9) << "head above hips";
    EXPECT_NEAR(p[3].z(), 0.98 - 0.9, 1e-9) << "foot below hips";
  }
  BvhClip z = parse_bvh(person_bvh(1.0, false));
  EXPECT_EQ(z.up, Axis::PosZ);
}

TEST(Bvh, OverridesWin)
{
  BvhReadOptions o;
  o.metres_per_unit = 0.5;
  o.up = Axis::PosZ;
  BvhClip c = parse_bvh(person_bvh(1.0, false), o);
  EXPECT_DOUBLE_EQ(c.metres_per_unit, 0.5);
  EXPECT_NEAR(world_positions(c, 0)[0].z(), 0.49, 1e-9);
}

TEST(Bvh, WorldFrameIsRightHanded)
{
  for (Axis a : {Axis::PosX, Axis::NegX, Axis::PosY, Axis::NegY, Axis::PosZ, Axis::NegZ}) {
    Eigen::Matrix3d r = file_to_world(a).toRotationMatrix();
    EXPECT_NEAR(r.determinant(), 1.0, 1e-12) << axis_name(a);
  }
  expect_near(file_to_world(Axis::NegZ) * Eigen::Vector3d(0, 0, -1), Eigen::Vector3d(0, 0, 1));
  expect_near(file_to_world(Axis::PosX) * Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 0, 1));
}

TEST(Bvh, MalformedFilesGiveClearErrors)
{
  const std::string good =
      chain_bvh("3 Zrotation Yrotation Xrotation", "0 0 0 0 0 0 0 0 0\n0 0 0 0 0 0 0 0 0\n", 2);
  // Truncated in the hierarchy.
  expect_error(good.substr(0, good.find("End Site")), {"bad.bvh", "unexpected end of file"});
  // Truncated in the motion: the second frame is missing.
  expect_error(good.substr(0, good.rfind("0 0 0 0 0 0 0 0 0")),
               {"bad.bvh:", "1 frames", "declares 2"});
  // A frame with too few values, reported at its line (line 19).
  expect_error(chain_bvh("3 Zrotation Yrotation Xrotation", "0 0 0 0 0 0 0 0\n", 1),
               {"bad.bvh:19:", "8 values", "declare 9"});
  expect_error(chain_bvh("3 Zrotation Yrotation Xrotation", "0 0 0 0 0 0 0 0 0 0\n", 1),
               {"bad.bvh:19:", "more than the 9"});
  // Channel count not matching the names.
  expect_error(chain_bvh("3 Zrotation Yrotation", "0 0 0 0 0 0 0 0\n", 1), {"bad.bvh:"});
  expect_error(chain_bvh("7 Zrotation Yrotation Xrotation", "0\n", 1),
               {"bad.bvh:9:", "channel count 7"});
  expect_error(chain_bvh("3 Zrotation Yrotation Wrotation", "0\n", 1),
               {"bad.bvh:9:", "unknown channel 'Wrotation'"});
  // NaN and huge numbers.
  expect_error(chain_bvh("3 Zrotation Yrotation Xrotation", "0 0 0 0 0 0 nan 0 0\n", 1),
               {"bad.bvh:19:", "non-finite"});
  expect_error(chain_bvh("3 Zrotation Yrotation Xrotation", "0 0 0 0 0 0 1e300 0 0\n", 1),
               {"bad.bvh:19:", "implausibly large"});
  expect_error(chain_bvh("3 Zrotation Yrotation Xrotation", "0 0 0 0 0 0 abc 0 0\n", 1),
               {"bad.bvh:19:", "expected a number"});
  // Missing MOTION.
  expect_error(good.substr(0, good.find("MOTION")), {"no MOTION section"});
  // Bad header values.
  expect_error(chain_bvh("3 Zrotation Yrotation Xrotation", "", 0), {"Frames:"});
  expect_error(chain_bvh("3 Zrotation Yrotation Xrotation", "0 0 0 0 0 0 0 0 0\n", 1, "-1"),
               {"Frame Time"});
  expect_error(chain_bvh("3 Zrotation Yrotation Xrotation", "0 0 0 0 0 0 0 0 0\n", 1, "nan"),
               {"Frame Time"});
  // Too many frames.
  expect_error(
      chain_bvh("3 Zrotation Yrotation Xrotation", "0 0 0 0 0 0 0 0 0\n0 0 0 0 0 0 0 0 0\n", 1),
      {"more frames"});
  // Empty input and garbage.
  expect_error("", {"empty file"});
  expect_error("HELLO", {"bad.bvh:1:", "'HIERARCHY'"});
  expect_error("HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 0\n JUNK\n}\n",
               {"bad.bvh:6:", "unexpected 'JUNK'"});
}

TEST(Bvh, EndlessNestingIsRejected)
{
  std::string text = "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 0\n";
  for (int i = 0; i < 100000; ++i)
    text += "JOINT J\n{\nOFFSET 0 0 1\nCHANNELS 0\n";
  expect_error(text, {"nested deeper than"});
  // Never closed.
  expect_error("HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 0\n", {"unexpected end of file"});
}

TEST(Bvh, MissingFileNamesThePath)
{
  try {
    read_bvh("/nonexistent/clip.bvh");
    FAIL();
  } catch (const std::runtime_error &e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/clip.bvh"), std::string::npos);
  }
}

TEST(Bvh, ReadsEveryRealClip)
{
  // The shipped CMU clips, and the development data beside the checkout where it is there.
  std::vector<std::string> dirs;
  if (!loco_test_data::mocap_dir().empty())
    dirs.push_back(loco_test_data::mocap_dir());
  const std::string dev = loco_test_data::shared_mocap_dir();
  if (!dev.empty())
    dirs.push_back(dev);
  else
    std::printf("note: LOCOMOTION_SHARED_DIR/mocap is not there: the Xia and SFU clips (not "
                "shipped) were not read\n");
  if (dirs.empty())
    GTEST_SKIP() << "no motion capture found: run through meson test";
  int files = 0, listed = 0;
  for (const std::string &dir : dirs)
    for (const auto &entry : std::filesystem::recursive_directory_iterator(dir))
      listed += entry.path().extension() == ".bvh";
  for (const std::string &dir : dirs)
    for (const auto &entry : std::filesystem::recursive_directory_iterator(dir)) {
      if (entry.path().extension() != ".bvh")
        continue;
      ++files;
      const std::string set = entry.path().parent_path().filename().string();
      BvhClip c = read_bvh(entry.path().string());
      SCOPED_TRACE(entry.path().string());
      // All three sets are Y-up; SFU is in inches, CMU and Xia in the CMU unit.
      EXPECT_EQ(c.up, Axis::PosY);
      EXPECT_NEAR(c.metres_per_unit, set == "sfu" ? 0.0254 : 0.0254 / 0.45, 1e-9);
      EXPECT_GT(c.extent_m, 1.3);
      EXPECT_LT(c.extent_m, 2.0);
      EXPECT_GT(c.frame_count(), 50);
      // Upright in the world frame: the root is above the ground and the head above the root at
      // every frame (131_01 bows deeply: hips down to 0.5 m, head only 0.27 m above them).
      const int head = c.find("Head");
      ASSERT_GE(head, 0);
      for (int i = 0; i < c.frame_count(); i += 10) {
        auto p = world_positions(c, i);
        EXPECT_GT(p[0].z(), 0.4);
        EXPECT_LT(p[0].z(), 1.2);
        EXPECT_GT(p[size_t(head)].z(), p[0].z() + 0.2);
      }
    }
  // Every clip in the folders, however many they hold.
  EXPECT_EQ(files, listed);
  EXPECT_GE(files, 14) << "the 14 shipped CMU clips at least";
}
