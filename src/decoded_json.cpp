#include "locomotion/decoded_json.hpp"

#include <nlohmann/json.hpp>

#include <cmath>

namespace locomotion
{

namespace
{

// Rounded to 1 / per_unit so lines stay short and stable; NaN (a joint behind the camera)
// becomes null, which JSON can carry.
nlohmann::ordered_json rounded(double x, double per_unit)
{
  if (!std::isfinite(x))
    return nullptr;
  return std::round(x * per_unit) / per_unit;
}

} // namespace

std::string decoded_json_line(const DecodedFrame &f, std::optional<std::int64_t> pts)
{
  using ojson = nlohmann::ordered_json;
  ojson tracks = ojson::array();
  for (const DecodedTrack &d : f.tracks) {
    const TrackObservation &t = d.track;
    ojson j2 = ojson::array(), j3 = ojson::array();
    for (int j = 0; j < kJointCount; ++j) {
      const cv::Point2d &p = d.joints2d[size_t(j)];
      const Eigen::Vector3d &w = d.joints3d.joints[size_t(j)];
      j2.push_back({rounded(p.x, 100), rounded(p.y, 100)});
      j3.push_back({rounded(w.x(), 1000), rounded(w.y(), 1000), rounded(w.z(), 1000)});
    }
    ojson tr;
    tr["id"] = t.id;
    tr["bbox"] = {t.bbox.x, t.bbox.y, t.bbox.width, t.bbox.height};
    tr["ground"] = {rounded(t.ground.x(), 1000), rounded(t.ground.y(), 1000)};
    tr["height"] = rounded(t.height, 1000);
    tr["speed"] = rounded(t.speed, 1000);
    tr["heading"] = rounded(t.heading, 10000);
    tr["mode"] = mode_name(d.mode);
    tr["phase"] = d.phase;
    tr["state"] = d.state;
    tr["confidence"] = rounded(d.confidence, 1000);
    tr["phi"] = rounded(d.phi, 10000);
    tr["joints2d"] = j2;
    tr["joints3d"] = j3;
    tracks.push_back(tr);
  }
  ojson line;
  line["frame"] = f.frame;
  line["pts"] = pts ? ojson(*pts) : ojson(nullptr);
  line["tracks"] = tracks;
  return line.dump();
}

} // namespace locomotion
