// The committed default model for core tests, found through meson test's environment.
#pragma once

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

} // namespace loco_test_model

// Declares `const LocomotionModel model` loaded from the default model, or skips the test.
#define REQUIRE_MODEL(model)                                                                       \
  std::string model##_path;                                                                        \
  if (!loco_test_model::find_model(model##_path))                                                  \
    GTEST_SKIP() << "LOCOMOTION_SOURCE_DIR/data/locomotion-model.json not found; run through "     \
                    "meson test";                                                                  \
  const locomotion::LocomotionModel model = locomotion::LocomotionModel::load(model##_path)
