// SPDX-License-Identifier: LGPL-2.1-or-later
// Where the tests find motion capture: the CMU clips shipped in the repository (data/mocap), and
// the development data beside the checkout (../shared/mocap: Xia and SFU clips, not shipped).
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

namespace loco_test_data
{

// data/mocap of the source tree named by LOCOMOTION_SOURCE_DIR (set by meson test), or "".
inline std::string mocap_dir()
{
  const char *source = std::getenv("LOCOMOTION_SOURCE_DIR");
  if (!source)
    return "";
  const std::filesystem::path dir = std::filesystem::path(source) / "data" / "mocap";
  return std::filesystem::exists(dir / "cmu") ? dir.string() : "";
}

// The shipped CMU clips' folder, or "".
inline std::string cmu_dir()
{
  const std::string d = mocap_dir();
  return d.empty() ? "" : d + "/cmu";
}

// $LOCOMOTION_SHARED_DIR/mocap where it exists (development data), or "".
inline std::string shared_mocap_dir()
{
  const char *shared = std::getenv("LOCOMOTION_SHARED_DIR");
  if (!shared)
    return "";
  const std::filesystem::path dir = std::filesystem::path(shared) / "mocap";
  return std::filesystem::exists(dir) ? dir.string() : "";
}

} // namespace loco_test_data

// Skips a test that renders scenes when not run through meson test (no LOCOMOTION_SOURCE_DIR).
#define REQUIRE_MOCAP()                                                                            \
  if (loco_test_data::mocap_dir().empty())                                                         \
  GTEST_SKIP() << "LOCOMOTION_SOURCE_DIR (with data/mocap/cmu) is not set: run through meson test"
