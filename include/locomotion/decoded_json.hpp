// SPDX-License-Identifier: LGPL-2.1-or-later
// The decoder's JSON Lines output (design.md "Outputs"): one line per frame, every frame.
#pragma once

#include "locomotion/decoder.hpp"

#include <cstdint>
#include <optional>
#include <string>

namespace locomotion
{

// One JSON line (no newline): {"frame", "pts", "tracks": [{"id", "bbox", "ground", "height",
// "speed", "heading", "mode", "phase", "state", "confidence", "phi", "joints2d", "joints3d"}]}, the
// design's keys first; pts in nanoseconds or null. read_truth() reads it back.
std::string decoded_json_line(const DecodedFrame &frame, std::optional<std::int64_t> pts);

} // namespace locomotion
