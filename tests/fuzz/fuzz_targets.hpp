// SPDX-License-Identifier: LGPL-2.1-or-later
// The parsers' fuzz targets, shared by the libFuzzer executables (fuzz_main.cpp) and the
// regression test that replays the corpora and every crasher found (test_fuzz_regressions.cpp).
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace loco_fuzz
{

// One parser: `parse` reads an input as a file of its kind and uses what it got a little,
// throwing whatever the parser throws.
struct Target {
  const char *name; // also the folder of its corpus and regressions under tests/fuzz
  const char *what; // what it runs, for messages
  void (*parse)(std::string_view data);
};

// bvh, camera, tsai, model, scene and truth.
const std::vector<Target> &targets();
// The target called `name`; throws std::invalid_argument naming the known ones.
const Target &target(const std::string &name);

// Runs a target on one input. Returns when the parser accepted the input or refused it with the
// documented std::runtime_error (or std::invalid_argument); any other exception escapes, and a
// crash or a sanitizer report is the bug it is.
void run(const Target &target, std::string_view data);

} // namespace loco_fuzz
