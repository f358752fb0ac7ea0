// SPDX-License-Identifier: LGPL-2.1-or-later
// libFuzzer entry of one target, named when compiling (-DLOCO_FUZZ_TARGET="bvh").
#include "fuzz_targets.hpp"

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
  static const loco_fuzz::Target &target = loco_fuzz::target(LOCO_FUZZ_TARGET);
  loco_fuzz::run(target, std::string_view(reinterpret_cast<const char *>(data), size));
  return 0;
}
