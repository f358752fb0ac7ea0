// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/decoded_json.hpp"

#include "locomotion/track_json.hpp"

#include <nlohmann/json.hpp>

namespace locomotion
{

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
      j2.push_back({rounded_json(p.x, 100), rounded_json(p.y, 100)});
      j3.push_back(
          {rounded_json(w.x(), 1000), rounded_json(w.y(), 1000), rounded_json(w.z(), 1000)});
    }
    ojson tr = track_json(t.id, t.bbox, t.ground, t.height, t.speed, t.heading, d.mode, d.phase,
                          d.state, d.confidence);
    tr["phase_confidence"] = rounded_json(d.phase_confidence, 10000);
    tr["phi"] = rounded_json(d.phi, 10000);
    tr["cadence"] = rounded_json(d.cadence, 10);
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
