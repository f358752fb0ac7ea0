// SPDX-License-Identifier: LGPL-2.1-or-later
// The per-track record of the JSON Lines schema (design.md "Outputs"), shared by the scene
// generator's truth and the decoder's output so the two cannot drift apart.
#pragma once

#include "locomotion/states.hpp"

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

namespace locomotion
{

// x rounded to 1 / per_unit (100: 0.01), so lines stay short and stable; NaN or infinity
// (a joint behind the camera) becomes null.
nlohmann::ordered_json rounded_json(double x, double per_unit);

// The design's keys in the design's order: id, bbox, ground, height, speed, heading, mode, phase,
// state, confidence (metres to the millimetre, heading to 0.1 mrad, confidence to 0.001).
nlohmann::ordered_json track_json(int id, const cv::Rect &bbox, const Eigen::Vector2d &ground,
                                  double height, double speed, double heading, Mode mode, int phase,
                                  int state, double confidence);

} // namespace locomotion
