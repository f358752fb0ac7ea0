// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/synth_truth.hpp"

#include "locomotion/track_json.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>
#include <fstream>
#include <stdexcept>

namespace locomotion
{

namespace
{

using nlohmann::json;

[[noreturn]] void fail(const std::string &source, int line, const std::string &what)
{
  throw std::runtime_error(source + ":" + std::to_string(line) + ": " + what);
}

double get_number(const json &obj, const char *key, const std::string &source, int line)
{
  if (!obj.contains(key) || !obj[key].is_number())
    fail(source, line, std::string("key \"") + key + "\" missing or not a number");
  return obj[key].get<double>();
}

// A whole number within int's range: converting any other number to int is undefined.
int to_int(const json &v, const std::string &what, const std::string &source, int line)
{
  const double x = v.is_number() ? v.get<double>() : std::nan("");
  if (!(x == std::floor(x) && std::abs(x) <= std::numeric_limits<int>::max()))
    fail(source, line,
         what + " must be a whole number within ±" +
             std::to_string(std::numeric_limits<int>::max()));
  return int(x);
}

int get_int(const json &obj, const char *key, const std::string &source, int line)
{
  if (!obj.contains(key))
    fail(source, line, std::string("key \"") + key + "\" missing");
  return to_int(obj[key], std::string("key \"") + key + "\"", source, line);
}

// An optional number: the fallback when the key is absent.
double optional_number(const json &obj, const char *key, double fallback, const std::string &source,
                       int line)
{
  if (!obj.contains(key))
    return fallback;
  if (!obj[key].is_number())
    fail(source, line, std::string("key \"") + key + "\" is not a number");
  return obj[key].get<double>();
}

} // namespace

std::string truth_json_line(const TruthFrame &f)
{
  // Insertion order, so lines read in the design's key order.
  using ojson = nlohmann::ordered_json;
  ojson tracks = ojson::array();
  for (const TruthTrack &t : f.tracks) {
    ojson joints = ojson::array();
    for (const cv::Point2d &p : t.joints2d)
      joints.push_back({rounded_json(p.x, 100), rounded_json(p.y, 100)});
    ojson tr = track_json(t.id, t.bbox, t.ground, t.height, t.speed, t.heading, t.mode, t.phase,
                          t.state, t.confidence);
    tr["phi"] = rounded_json(t.phi, 10000);
    tr["joints2d"] = joints;
    tr["visible"] = rounded_json(t.visible, 1000);
    tracks.push_back(tr);
  }
  ojson line;
  line["frame"] = f.frame;
  line["pts"] = f.pts ? ojson(*f.pts) : ojson(nullptr);
  line["tracks"] = tracks;
  return line.dump();
}

TruthFrame parse_truth_line(const std::string &text, const std::string &source, int line)
{
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception &e) { // parse_error, and out_of_range for a number like 1e999
    fail(source, line, std::string("not valid JSON: ") + e.what());
  }
  TruthFrame f;
  if (!j.is_object() || !j.contains("frame") || !j["frame"].is_number_integer())
    fail(source, line, "key \"frame\" missing or not an integer");
  f.frame = to_int(j["frame"], "key \"frame\"", source, line);
  if (j.contains("pts") && j["pts"].is_number_integer()) {
    // Beyond int64 (about 292 years in ns) a pts is not one.
    if (j["pts"].is_number_unsigned() &&
        j["pts"].get<std::uint64_t>() > std::uint64_t(std::numeric_limits<std::int64_t>::max()))
      fail(source, line, "key \"pts\" is beyond a 64-bit time in nanoseconds");
    f.pts = j["pts"].get<std::int64_t>();
  }
  if (!j.contains("tracks") || !j["tracks"].is_array())
    fail(source, line, "key \"tracks\" missing or not a list");
  for (const json &t : j["tracks"]) {
    if (!t.is_object())
      fail(source, line, "each of \"tracks\" must be an object {\"id\", \"bbox\", ...}");
    TruthTrack tr;
    tr.id = get_int(t, "id", source, line);
    const json &b = t.value("bbox", json());
    if (!b.is_array() || b.size() != 4)
      fail(source, line, "key \"bbox\" must be [x, y, w, h]");
    tr.bbox = cv::Rect(
        to_int(b[0], "key \"bbox\" x", source, line), to_int(b[1], "key \"bbox\" y", source, line),
        to_int(b[2], "key \"bbox\" w", source, line), to_int(b[3], "key \"bbox\" h", source, line));
    const json &g = t.value("ground", json());
    if (!g.is_array() || g.size() != 2 || !g[0].is_number() || !g[1].is_number())
      fail(source, line, "key \"ground\" must be [x, y] in metres");
    tr.ground = {g[0].get<double>(), g[1].get<double>()};
    tr.height = get_number(t, "height", source, line);
    tr.speed = get_number(t, "speed", source, line);
    tr.heading = get_number(t, "heading", source, line);
    if (!t.contains("mode") || !t["mode"].is_string())
      fail(source, line, "key \"mode\" missing or not a string");
    try {
      tr.mode = mode_from_name(t["mode"].get<std::string>().c_str());
    } catch (const std::invalid_argument &e) {
      fail(source, line, e.what());
    }
    tr.phase = get_int(t, "phase", source, line);
    tr.state = get_int(t, "state", source, line);
    tr.confidence = get_number(t, "confidence", source, line);
    tr.phi = optional_number(t, "phi", 0.0, source, line);
    tr.visible = optional_number(t, "visible", 1.0, source, line);
    tr.cadence = optional_number(t, "cadence", NAN, source, line);
    if (t.contains("joints2d")) {
      const json &js = t["joints2d"];
      if (!js.is_array() || js.size() != size_t(kJointCount))
        fail(source, line,
             "key \"joints2d\" must list " + std::to_string(kJointCount) + " [x, y] points");
      // null: a joint the decoder could not project (behind the camera).
      auto coordinate = [&](const json &v) {
        if (v.is_null())
          return std::numeric_limits<double>::quiet_NaN();
        if (!v.is_number())
          fail(source, line, "key \"joints2d\" holds something that is not a number");
        return v.get<double>();
      };
      for (size_t i = 0; i < js.size(); ++i) {
        if (!js[i].is_array() || js[i].size() != 2)
          fail(source, line, "key \"joints2d\" must list [x, y] points");
        tr.joints2d[i] = {coordinate(js[i][0]), coordinate(js[i][1])};
      }
    }
    f.tracks.push_back(tr);
  }
  return f;
}

std::vector<TruthFrame> read_truth(const std::string &path)
{
  std::ifstream in(path);
  if (!in)
    throw std::runtime_error(path + ": cannot open the JSON Lines file");
  return parse_truth(in, path);
}

std::vector<TruthFrame> parse_truth(std::istream &in, const std::string &source)
{
  std::vector<TruthFrame> frames;
  std::string text;
  for (int line = 1; std::getline(in, text); ++line)
    if (!text.empty())
      frames.push_back(parse_truth_line(text, source, line));
  return frames;
}

} // namespace locomotion
