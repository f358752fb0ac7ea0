// SPDX-License-Identifier: LGPL-2.1-or-later
#include "fuzz_targets.hpp"

#include "locomotion/bvh.hpp"
#include "locomotion/camera_file.hpp"
#include "locomotion/model.hpp"
#include "locomotion/synth_scene.hpp"
#include "locomotion/synth_truth.hpp"
#include "locomotion/tsai.hpp"

#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <string>

namespace loco_fuzz
{

namespace
{

// The repository: $LOCOMOTION_SOURCE_DIR (set by meson test), else where it was built from.
std::string source_dir()
{
  const char *dir = std::getenv("LOCOMOTION_SOURCE_DIR");
  return dir && *dir ? dir : LOCOMOTION_FUZZ_SOURCE_DIR;
}

void bvh(std::string_view data)
{
  const locomotion::BvhClip clip = locomotion::parse_bvh(std::string(data), {}, "fuzz.bvh");
  // A clip the reader accepted must pose without throwing.
  locomotion::world_positions_at(clip, clip.duration() / 2);
}

void camera(std::string_view data)
{
  const locomotion::Camera c = locomotion::parse_camera_file(std::string(data), "fuzz-camera");
  const cv::Size size = c.image_size();
  const cv::Point2d centre((size.width - 1) / 2.0, (size.height - 1) / 2.0);
  if (const auto ground = c.ground_point(centre))
    c.project(*ground);
}

void tsai(std::string_view data)
{
  const locomotion::TsaiCamera t = locomotion::parse_tsai_xml(std::string(data), "fuzz.xml");
  locomotion::fit_tsai_camera(t);
}

void model(std::string_view data)
{
  const auto m = locomotion::LocomotionModel::parse(std::string(data), "fuzz-model.json");
  for (locomotion::Mode mode :
       {locomotion::Mode::Walk, locomotion::Mode::Run, locomotion::Mode::Stand})
    m.pose(mode, 0.3, m.height());
}

void scene(std::string_view data)
{
  // Clips by the names the shipped scenes use, cameras relative to bench/scenes as theirs are.
  static const bool env_set = [] {
    const std::string mocap = source_dir() + "/data/mocap";
    return setenv("LOCOMOTION_MOCAP_PATH", mocap.c_str(), 0) == 0;
  }();
  (void)env_set;
  static const std::string base = source_dir() + "/bench/scenes";
  const locomotion::Scene s = locomotion::parse_scene(std::string(data), base, "fuzz-scene.json");
  s.frame_count();
}

void truth(std::string_view data)
{
  std::istringstream in{std::string(data)};
  locomotion::parse_truth(in, "fuzz-truth.jsonl");
}

} // namespace

const std::vector<Target> &targets()
{
  static const std::vector<Target> all = {
      {"bvh", "parse_bvh, then forward kinematics mid-clip", bvh},
      {"camera", "parse_camera_file (FileStorage YAML/JSON or Tsai XML)", camera},
      {"tsai", "parse_tsai_xml, then fit_tsai_camera", tsai},
      {"model", "LocomotionModel::parse, then a pose of each mode", model},
      {"scene", "parse_scene relative to bench/scenes", scene},
      {"truth", "parse_truth (JSON Lines truth or decoder output)", truth}};
  return all;
}

const Target &target(const std::string &name)
{
  std::string known;
  for (const Target &t : targets()) {
    if (name == t.name)
      return t;
    known += (known.empty() ? "" : ", ") + std::string(t.name);
  }
  throw std::invalid_argument("no fuzz target \"" + name + "\" (known: " + known + ")");
}

void run(const Target &target, std::string_view data)
{
  try {
    target.parse(data);
  } catch (const std::runtime_error &) {
  } catch (const std::invalid_argument &) {
  }
}

} // namespace loco_fuzz
