// SPDX-License-Identifier: LGPL-2.1-or-later
// The locomotion model: rotation averaging, the committed default model's physics, its file
// format and errors, and that it rebuilds from the shipped CMU clips (data/mocap/cmu).
#include "locomotion/model.hpp"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include "../common/test_data.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

using namespace locomotion;

namespace
{

std::string env_dir(const char *var, const char *sub)
{
  const char *d = std::getenv(var);
  if (!d)
    return "";
  std::string dir = std::string(d) + "/" + sub;
  return std::filesystem::exists(dir) ? dir : "";
}

std::string default_model_path()
{
  std::string data = env_dir("LOCOMOTION_SOURCE_DIR", "data");
  return data.empty() ? "" : data + "/locomotion-model.json";
}

#define REQUIRE_DEFAULT_MODEL()                                                                    \
  const std::string model_path = default_model_path();                                             \
  if (model_path.empty())                                                                          \
    GTEST_SKIP() << "LOCOMOTION_SOURCE_DIR/data not found; run through meson test";                \
  const LocomotionModel model = LocomotionModel::load(model_path)

double angle_between(const Eigen::Quaterniond &a, const Eigen::Quaterniond &b)
{
  return a.angularDistance(b);
}

double lowest_foot(const Pose &p)
{
  return std::min(
      {p[Joint::LAnkle].z(), p[Joint::RAnkle].z(), p[Joint::LToe].z(), p[Joint::RToe].z()});
}

std::string read_text(const std::string &path)
{
  std::ifstream in(path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Asserts that two JSON trees match, numbers within tol; where names the position.
void expect_json_near(const nlohmann::json &a, const nlohmann::json &b, double tol,
                      const std::string &where)
{
  if (a.is_number() && b.is_number()) {
    EXPECT_NEAR(a.get<double>(), b.get<double>(), tol) << where;
    return;
  }
  ASSERT_EQ(a.type(), b.type()) << where;
  if (a.is_object()) {
    ASSERT_EQ(a.size(), b.size()) << where;
    for (auto it = a.begin(); it != a.end(); ++it) {
      ASSERT_TRUE(b.contains(it.key())) << where << "." << it.key();
      expect_json_near(it.value(), b[it.key()], tol, where + "." + it.key());
    }
  } else if (a.is_array()) {
    ASSERT_EQ(a.size(), b.size()) << where;
    for (size_t i = 0; i < a.size(); ++i)
      expect_json_near(a[i], b[i], tol, where + "[" + std::to_string(i) + "]");
  } else {
    EXPECT_EQ(a, b) << where;
  }
}

// Expects LocomotionModel::parse to throw with every fragment in the message.
void expect_parse_error(const std::string &text, const std::vector<std::string> &fragments)
{
  try {
    LocomotionModel::parse(text, "bad.json");
    FAIL() << "no exception";
  } catch (const std::runtime_error &e) {
    for (const auto &f : fragments)
      EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << e.what();
  }
}

} // namespace

TEST(Model, AverageRotationFindsTheMeanAndIgnoresSign)
{
  const Eigen::Quaterniond mean(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  std::vector<Eigen::Quaterniond> qs;
  // Perturbations in symmetric pairs about the mean, some stored with the opposite sign.
  const std::vector<Eigen::Vector3d> axes = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                             Eigen::Vector3d(1, 1, 0).normalized()};
  for (const Eigen::Vector3d &axis : axes) {
    for (double a : {0.3, -0.3}) {
      Eigen::Quaterniond q = mean * Eigen::Quaterniond(Eigen::AngleAxisd(a, axis));
      if (a < 0)
        q.coeffs() = -q.coeffs();
      qs.push_back(q);
    }
  }
  EXPECT_LT(angle_between(average_rotation(qs), mean), 1e-9);
  EXPECT_LT(angle_between(average_rotation({mean}), mean), 1e-12);
  EXPECT_THROW(average_rotation({}), std::invalid_argument);
}

TEST(Model, JointFramesReproduceAPoseThroughForwardKinematics)
{
  REQUIRE_DEFAULT_MODEL();
  // Local rotations recovered from a model pose and put back through forward kinematics give
  // the same pose: frames and rotations are consistent with the skeleton.
  for (double phi : {0.0, 0.3, 0.61}) {
    Pose p = model.pose(Mode::Walk, phi, 1.7);
    JointRotations r = local_rotations(joint_frames(p));
    Pose q = model.forward_kinematics(r, p[Joint::Hips].z(), 1.7);
    for (int j = 0; j < kJointCount; ++j)
      EXPECT_LT((p.joints[size_t(j)] - q.joints[size_t(j)]).norm(), 1e-9) << joint_name(Joint(j));
  }
}

TEST(Model, DefaultModelHasPlausibleGait)
{
  REQUIRE_DEFAULT_MODEL();
  EXPECT_GE(model.height(), 1.5);
  EXPECT_LE(model.height(), 2.0);
  EXPECT_GE(model.cycle_duration(Mode::Walk), 0.9);
  EXPECT_LE(model.cycle_duration(Mode::Walk), 1.4);
  EXPECT_GE(model.cycle_duration(Mode::Run), 0.55);
  EXPECT_LE(model.cycle_duration(Mode::Run), 0.9);
  EXPECT_GE(model.speed(Mode::Walk), 0.8);
  EXPECT_LE(model.speed(Mode::Walk), 1.8);
  EXPECT_GT(model.speed(Mode::Run), 1.5 * model.speed(Mode::Walk));
  EXPECT_LT(model.speed(Mode::Stand), 0.1);
  for (Mode m : {Mode::Walk, Mode::Run}) {
    EXPECT_NEAR(model.stride_length(m), model.speed(m) * model.cycle_duration(m),
                0.02 * model.stride_length(m));
    EXPECT_GE(model.sample_count(m), 2);
    EXPECT_GE(model.cycle_duration_stat(m).std, 0.0);
    EXPECT_LT(model.cycle_duration_stat(m).std, 0.1 * model.cycle_duration(m));
  }
  EXPECT_NE(model.attribution().find("mocap.cs.cmu.edu"), std::string::npos);
  EXPECT_NE(model.attribution().find("NSF EIA-0196217"), std::string::npos);
  // A stand clip and several walks and runs (DefaultModelAveragesEveryShippedWalkAndRun).
  EXPECT_GT(model.sources().size(), 3u);
}

TEST(Model, PosesStandOnTheGroundUnderTheHips)
{
  REQUIRE_DEFAULT_MODEL();
  const double h = 1.75;
  double run_highest_low_point = -1;
  for (int s = 0; s < 64; ++s) {
    double phi = s / 64.0;
    Pose w = model.pose(Mode::Walk, phi, h);
    EXPECT_NEAR(w[Joint::Hips].x(), 0.0, 1e-12);
    EXPECT_NEAR(w[Joint::Hips].y(), 0.0, 1e-12);
    // Walking always has a foot on the ground: the lowest foot joint is just above the floor.
    EXPECT_GT(lowest_foot(w), -0.02) << phi;
    // (At heel strike the lowest joint is the ankle, about 8 cm up.)
    EXPECT_LT(lowest_foot(w), 0.10) << phi;
    // Upright: hips to head within 15° of vertical, hips at about half the stature.
    Eigen::Vector3d trunk = w[Joint::Head] - w[Joint::Hips];
    EXPECT_GT(trunk.z(), trunk.norm() * std::cos(15 * M_PI / 180));
    EXPECT_NEAR(w[Joint::Hips].z() / h, 0.55, 0.06);
    Pose r = model.pose(Mode::Run, phi, h);
    EXPECT_GT(lowest_foot(r), -0.03) << phi;
    run_highest_low_point = std::max(run_highest_low_point, lowest_foot(r));
  }
  // Running has a flight phase: at some phase both feet are clearly off the ground.
  EXPECT_GT(run_highest_low_point, 0.08);
  Pose st = model.pose(Mode::Stand, 0.0, h);
  EXPECT_GT(lowest_foot(st), -0.02);
  EXPECT_LT(lowest_foot(st), 0.08);
  for (Joint toe : {Joint::LToe, Joint::RToe})
    EXPECT_LT(st[toe].z(), 0.1);
  EXPECT_LT(knee_flexion(st, true), 30 * M_PI / 180);
  EXPECT_LT(knee_flexion(st, false), 30 * M_PI / 180);
}

TEST(Model, PhaseOriginIsTheRightLegPassingTheLeft)
{
  REQUIRE_DEFAULT_MODEL();
  for (Mode m : {Mode::Walk, Mode::Run}) {
    SCOPED_TRACE(mode_name(m));
    auto ahead = [&](double phi) {
      Pose p = model.pose(m, phi, 1.75);
      return p[Joint::RAnkle].x() - p[Joint::LAnkle].x();
    };
    EXPECT_NEAR(ahead(0.0), 0.0, 0.05);
    EXPECT_NEAR(ahead(0.5), 0.0, 0.05);
    EXPECT_GT(ahead(1.0 / 64), ahead(0.0)) << "right ankle moving forward at φ = 0";
    EXPECT_GT(ahead(0.25), 0.2);
    EXPECT_LT(ahead(0.75), -0.2);
  }
}

TEST(Model, PosesScaleInterpolateAndWrap)
{
  REQUIRE_DEFAULT_MODEL();
  for (Mode m : {Mode::Walk, Mode::Run, Mode::Stand}) {
    SCOPED_TRACE(mode_name(m));
    for (double phi : {0.0, 0.123, 0.5, 0.97}) {
      Pose a = model.pose(m, phi, 1.6), b = model.pose(m, phi, 3.2);
      Pose wrapped = model.pose(m, phi + 2.0, 1.6), negative = model.pose(m, phi - 1.0, 1.6);
      JointRotations rot = model.rotations(m, phi);
      Pose fk = model.forward_kinematics(rot, model.root_height(m, phi, 1.6), 1.6);
      for (int j = 0; j < kJointCount; ++j) {
        EXPECT_LT((b.joints[size_t(j)] - 2.0 * a.joints[size_t(j)]).norm(), 1e-9);
        EXPECT_LT((wrapped.joints[size_t(j)] - a.joints[size_t(j)]).norm(), 1e-9);
        EXPECT_LT((negative.joints[size_t(j)] - a.joints[size_t(j)]).norm(), 1e-9);
        EXPECT_LT((fk.joints[size_t(j)] - a.joints[size_t(j)]).norm(), 1e-12);
      }
    }
  }
  for (int k = 0; k < kPhases; ++k) {
    Pose a = model.phase_pose(Mode::Run, k, 1.8), b = model.pose(Mode::Run, k / 16.0, 1.8);
    for (int j = 0; j < kJointCount; ++j)
      EXPECT_LT((a.joints[size_t(j)] - b.joints[size_t(j)]).norm(), 1e-12);
  }
  // Continuous in φ, across the wrap too: no joint jumps more than 4 cm per 1/256 cycle, and
  // bone lengths stay those of the skeleton.
  for (Mode m : {Mode::Walk, Mode::Run}) {
    Pose prev = model.pose(m, -1.0 / 256, 1.75);
    for (int s = 0; s <= 256; ++s) {
      Pose p = model.pose(m, s / 256.0, 1.75);
      for (int j = 0; j < kJointCount; ++j) {
        EXPECT_LT((p.joints[size_t(j)] - prev.joints[size_t(j)]).norm(), 0.04);
        if (j > 0) {
          Joint parent = joint_parent(Joint(j));
          EXPECT_NEAR((p.joints[size_t(j)] - p[parent]).norm(), model.offset(Joint(j), 1.75).norm(),
                      1e-9);
        }
      }
      prev = p;
    }
  }
  EXPECT_THROW(model.phase_pose(Mode::Walk, 16, 1.7), std::invalid_argument);
  EXPECT_THROW(model.phase_pose(Mode::Walk, -1, 1.7), std::invalid_argument);
  EXPECT_THROW(model.pose(Mode::Walk, std::nan(""), 1.7), std::invalid_argument);
  EXPECT_THROW(model.pose(Mode::Walk, 0.1, 0.0), std::invalid_argument);
}

TEST(Model, KneeAndHipAnglesFollowGaitLiterature)
{
  REQUIRE_DEFAULT_MODEL();
  double walk_max = 0, run_max = 0, walk_hip_min = 1, walk_hip_max = -1;
  for (int s = 0; s < 64; ++s) {
    Pose w = model.pose(Mode::Walk, s / 64.0, 1.75), r = model.pose(Mode::Run, s / 64.0, 1.75);
    walk_max = std::max(walk_max, knee_flexion(w, false));
    run_max = std::max(run_max, knee_flexion(r, false));
    walk_hip_min = std::min(walk_hip_min, hip_flexion(w, false));
    walk_hip_max = std::max(walk_hip_max, hip_flexion(w, false));
  }
  const double deg = 180 / M_PI;
  // Walking swing knee flexion about 60-70°, running's larger (90° and more).
  EXPECT_GT(walk_max * deg, 55);
  EXPECT_LT(walk_max * deg, 80);
  EXPECT_GT(run_max * deg, 85);
  EXPECT_GT(walk_hip_max * deg, 20);
  EXPECT_LT(walk_hip_min * deg, -10);
}

TEST(Model, SaveAndLoadRoundTrip)
{
  REQUIRE_DEFAULT_MODEL();
  const std::string path =
      (std::filesystem::temp_directory_path() / "test_model_roundtrip.json").string();
  model.save(path);
  LocomotionModel again = LocomotionModel::load(path);
  std::filesystem::remove(path);
  EXPECT_EQ(again.to_json(), model.to_json());
  EXPECT_DOUBLE_EQ(again.cycle_duration(Mode::Walk), model.cycle_duration(Mode::Walk));
  Pose a = model.pose(Mode::Walk, 0.4, 1.7), b = again.pose(Mode::Walk, 0.4, 1.7);
  // Stored to 1e-6, and quaternions renormalised on loading.
  for (int j = 0; j < kJointCount; ++j)
    EXPECT_LT((a.joints[size_t(j)] - b.joints[size_t(j)]).norm(), 1e-6);
}

TEST(Model, BadFilesGiveClearErrors)
{
  REQUIRE_DEFAULT_MODEL();
  nlohmann::json good = nlohmann::json::parse(model.to_json());
  expect_parse_error("{not json", {"bad.json", "not valid JSON"});
  // A number beyond double is nlohmann's out_of_range, not a parse_error (found by fuzzing).
  expect_parse_error("{\"version\": 1e999}", {"bad.json", "not valid JSON", "number overflow"});
  expect_parse_error("[]", {"bad.json", "model is not a JSON object"});
  nlohmann::json j = good;
  j["version"] = 99;
  expect_parse_error(j.dump(), {"unsupported model version 99", "reads version 1"});
  j = good;
  j["modes"].erase("run");
  expect_parse_error(j.dump(), {"missing key 'modes.run'"});
  j = good;
  j["modes"]["walk"]["rotations"][3][0] = 5.0;
  expect_parse_error(j.dump(), {"modes.walk.rotations[3]", "unit quaternion", "Hips"});
  j = good;
  j["modes"]["walk"]["root_height"].erase(0);
  expect_parse_error(j.dump(), {"modes.walk.root_height", "array of 64"});
  j = good;
  j["skeleton"]["joints"][2] = "Chest";
  expect_parse_error(j.dump(), {"skeleton.joints[2]", "\"Neck\""});
  j = good;
  j["height_m"] = "tall";
  expect_parse_error(j.dump(), {"'height_m' must be a number"});
  EXPECT_THROW(LocomotionModel::load("/nonexistent/model.json"), std::runtime_error);
}

TEST(Model, BuildNeedsEveryMode)
{
  const std::string cmu = loco_test_data::cmu_dir();
  if (cmu.empty())
    GTEST_SKIP() << "LOCOMOTION_SOURCE_DIR/data/mocap/cmu not found; run through meson test";
  try {
    LocomotionModel::build(
        {{cmu + "/07_01_walk.bvh", Mode::Walk}, {cmu + "/standing_idle.bvh", Mode::Stand}},
        kCmuAttribution);
    FAIL() << "no exception without a run clip";
  } catch (const std::runtime_error &e) {
    EXPECT_NE(std::string(e.what()).find("no usable run"), std::string::npos) << e.what();
  }
  EXPECT_THROW(LocomotionModel::build({}, "", 60), std::invalid_argument);
}

TEST(Model, DefaultModelRebuildsFromTheCmuClips)
{
  REQUIRE_DEFAULT_MODEL();
  const std::string cmu = loco_test_data::cmu_dir();
  if (cmu.empty())
    GTEST_SKIP() << "LOCOMOTION_SOURCE_DIR/data/mocap/cmu not found; run through meson test";
  std::vector<ModelSource> sources;
  for (const std::string &s : model.sources()) {
    size_t colon = s.find(':');
    ASSERT_NE(colon, std::string::npos) << s;
    sources.push_back(
        {cmu + "/" + s.substr(colon + 1), mode_from_name(s.substr(0, colon).c_str())});
  }
  LocomotionModel rebuilt =
      LocomotionModel::build(sources, model.attribution(), model.samples_per_cycle());
  expect_json_near(nlohmann::json::parse(rebuilt.to_json()),
                   nlohmann::json::parse(read_text(model_path)), 2e-6, "model");
  // Compact: a few hundred KB at most.
  EXPECT_LT(std::filesystem::file_size(model_path), 300u * 1024u);
}

// The default model is made of every walk and run clip shipped in data/mocap/cmu (the folder,
// however many it holds), except the stylised start-walk-stop takes of subject 131.
TEST(Model, DefaultModelAveragesEveryShippedWalkAndRun)
{
  REQUIRE_DEFAULT_MODEL();
  const std::string cmu = loco_test_data::cmu_dir();
  if (cmu.empty())
    GTEST_SKIP() << "LOCOMOTION_SOURCE_DIR/data/mocap/cmu not found; run through meson test";
  const std::vector<std::string> &sources = model.sources();
  std::set<std::string> subjects[2];
  for (const auto &entry : std::filesystem::directory_iterator(cmu)) {
    const std::string name = entry.path().filename().string();
    for (Mode mode : {Mode::Walk, Mode::Run}) {
      const std::string suffix = std::string("_") + mode_name(mode) + ".bvh";
      if (name.size() <= suffix.size() ||
          name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
        continue;
      EXPECT_NE(
          std::find(sources.begin(), sources.end(), std::string(mode_name(mode)) + ":" + name),
          sources.end())
          << name << " is not in the default model";
      subjects[int(mode)].insert(name.substr(0, name.find('_')));
    }
  }
  // Many people, not one: the model's cycles come from several subjects per mode.
  EXPECT_GE(subjects[0].size(), 5u);
  EXPECT_GE(subjects[1].size(), 3u);
  EXPECT_GE(model.sample_count(Mode::Walk), 15);
  EXPECT_GE(model.sample_count(Mode::Run), 6);
}

TEST(Model, ModelReproducesItsSourceCycles)
{
  REQUIRE_DEFAULT_MODEL();
  const std::string cmu = loco_test_data::cmu_dir();
  if (cmu.empty())
    GTEST_SKIP() << "LOCOMOTION_SOURCE_DIR/data/mocap/cmu not found; run through meson test";
  // The mean of the source cycles' joint positions (each clip scaled to the model height) against
  // the model pose: averaging rotations and fixing bone lengths keeps the shape within a few cm.
  for (Mode mode : {Mode::Walk, Mode::Run}) {
    SCOPED_TRACE(mode_name(mode));
    std::vector<std::pair<double, std::vector<Cycle>>> clips; // scale, cycles
    size_t cycles = 0;
    for (const std::string &s : model.sources()) {
      const size_t colon = s.find(':');
      if (mode_from_name(s.substr(0, colon).c_str()) != mode)
        continue;
      BvhClip clip = read_bvh(cmu + "/" + s.substr(colon + 1));
      clips.emplace_back(model.height() / body_track(clip).stature_m, extract_cycles(clip));
      cycles += clips.back().second.size();
    }
    ASSERT_GT(cycles, 0u);
    double sum = 0;
    int count = 0;
    for (int s = 0; s < 64; s += 4) {
      Pose p = model.pose(mode, s / 64.0, model.height());
      for (int j = 0; j < kJointCount; ++j) {
        Eigen::Vector3d mean = Eigen::Vector3d::Zero();
        for (const auto &[scale, cs] : clips)
          for (const Cycle &c : cs)
            mean += c.poses[size_t(s)].joints[size_t(j)] * scale / double(cycles);
        sum += (mean - p.joints[size_t(j)]).squaredNorm();
        ++count;
      }
    }
    EXPECT_LT(std::sqrt(sum / count), 0.04) << "RMS joint distance (m)";
  }
}
