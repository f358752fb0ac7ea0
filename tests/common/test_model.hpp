// SPDX-License-Identifier: LGPL-2.1-or-later
// The committed default model for core tests, found through meson test's environment, and the
// camera the template and decoder tests look through.
#pragma once

#include <locomotion/camera.hpp>
#include <locomotion/model.hpp>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace loco_test_model
{

// data/locomotion-model.json of the source tree named by LOCOMOTION_SOURCE_DIR; false if absent.
inline bool find_model(std::string &path)
{
  const char *source = std::getenv("LOCOMOTION_SOURCE_DIR");
  if (!source)
    return false;
  path = (std::filesystem::path(source) / "data" / "locomotion-model.json").string();
  return std::filesystem::exists(path);
}

// 640 × 480, 4 m up, tilted down 20°, looking along +Y, 600 px focal length.
inline locomotion::Camera test_camera()
{
  return locomotion::Camera::from_simple({640, 480, 600, 4.0, 20});
}

} // namespace loco_test_model

// Declares `const LocomotionModel model` loaded from the default model, or skips the test.
#define REQUIRE_MODEL(model)                                                                       \
  std::string model##_path;                                                                        \
  if (!loco_test_model::find_model(model##_path))                                                  \
    GTEST_SKIP() << "LOCOMOTION_SOURCE_DIR/data/locomotion-model.json not found; run through "     \
                    "meson test";                                                                  \
  const locomotion::LocomotionModel model = locomotion::LocomotionModel::load(model##_path)
