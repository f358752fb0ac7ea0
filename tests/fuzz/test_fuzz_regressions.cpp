// SPDX-License-Identifier: LGPL-2.1-or-later
// Every file of the fuzz targets' seed corpora (tests/fuzz/corpus/TARGET) and every crasher the
// fuzzers found (tests/fuzz/regressions/TARGET, each fixed) goes through its parser: it must be
// accepted or refused with the documented error, never crash or throw anything else. Under the
// ASan + UBSan build (scripts/sanitize.sh) a memory error or undefined behaviour fails it too.
#include "fuzz_targets.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace
{

std::string fuzz_dir()
{
  const char *dir = std::getenv("LOCOMOTION_SOURCE_DIR");
  return std::string(dir && *dir ? dir : LOCOMOTION_FUZZ_SOURCE_DIR) + "/tests/fuzz";
}

std::string read_bytes(const fs::path &path)
{
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// The files of one folder of tests/fuzz, in name order.
std::vector<fs::path> inputs(const std::string &folder, const std::string &target)
{
  std::vector<fs::path> out;
  const fs::path dir = fs::path(fuzz_dir()) / folder / target;
  if (fs::is_directory(dir))
    for (const auto &entry : fs::directory_iterator(dir))
      if (entry.is_regular_file())
        out.push_back(entry.path());
  std::sort(out.begin(), out.end());
  return out;
}

} // namespace

// The seeds are real files (or cut from them): each must parse, so that fuzzing starts from
// inputs that reach past the parser's first checks.
TEST(FuzzRegressions, SeedCorporaParse)
{
  for (const auto &target : loco_fuzz::targets()) {
    const auto seeds = inputs("corpus", target.name);
    EXPECT_FALSE(seeds.empty()) << "no seeds in tests/fuzz/corpus/" << target.name;
    for (const fs::path &seed : seeds) {
      try {
        target.parse(read_bytes(seed));
      } catch (const std::exception &e) {
        ADD_FAILURE() << seed.string() << ": " << target.what << " refused a seed: " << e.what();
      }
    }
  }
}

// Each crasher, once fixed, is refused with the documented error (or parsed).
TEST(FuzzRegressions, CrashersAreRefusedCleanly)
{
  for (const auto &target : loco_fuzz::targets())
    for (const fs::path &crasher : inputs("regressions", target.name)) {
      try {
        loco_fuzz::run(target, read_bytes(crasher));
      } catch (const std::exception &e) {
        ADD_FAILURE() << crasher.string() << ": " << target.what
                      << " threw an undocumented exception: " << e.what();
      }
    }
}
