// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/track_json.hpp"

#include <cmath>

namespace locomotion
{

nlohmann::ordered_json rounded_json(double x, double per_unit)
{
  if (!std::isfinite(x))
    return nullptr;
  // Dividing by the integer factor gives the double nearest the decimal, so the text prints
  // short ("0.1745", not "0.17450000000000002").
  return std::round(x * per_unit) / per_unit;
}

nlohmann::ordered_json track_json(int id, const cv::Rect &bbox, const Eigen::Vector2d &ground,
                                  double height, double speed, double heading, Mode mode, int phase,
                                  int state, double confidence)
{
  nlohmann::ordered_json t;
  t["id"] = id;
  t["bbox"] = {bbox.x, bbox.y, bbox.width, bbox.height};
  t["ground"] = {rounded_json(ground.x(), 1000), rounded_json(ground.y(), 1000)};
  t["height"] = rounded_json(height, 1000);
  t["speed"] = rounded_json(speed, 1000);
  t["heading"] = rounded_json(heading, 10000);
  t["mode"] = mode_name(mode);
  t["phase"] = phase;
  t["state"] = state;
  t["confidence"] = rounded_json(confidence, 1000);
  return t;
}

} // namespace locomotion
