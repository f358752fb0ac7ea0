// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/synth_scene.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

namespace locomotion
{

namespace
{

using nlohmann::json;
namespace fs = std::filesystem;

// Where in the scene file a value is, for messages: "scene.json: people[0].segments[1].mode".
struct Where {
  std::string source, path;
  Where at(const std::string &key) const { return {source, path.empty() ? key : path + "." + key}; }
  Where at(size_t i) const { return {source, path + "[" + std::to_string(i) + "]"}; }
  [[noreturn]] void fail(const std::string &what) const
  {
    throw std::runtime_error(source + ": " + (path.empty() ? "" : path + ": ") + what);
  }
};

// Rejects keys the format does not know: a typo would otherwise be silently ignored.
void check_keys(const json &obj, const Where &w, const std::set<std::string> &allowed)
{
  if (!obj.is_object())
    w.fail("must be a JSON object");
  for (const auto &item : obj.items())
    if (!allowed.count(item.key())) {
      std::string list;
      for (const auto &k : allowed)
        list += (list.empty() ? "" : ", ") + k;
      w.fail("unknown key \"" + item.key() + "\"; allowed keys: " + list);
    }
}

double number(const json &obj, const std::string &key, const Where &w, double fallback, double lo,
              double hi)
{
  if (!obj.contains(key))
    return fallback;
  const json &v = obj[key];
  if (!v.is_number())
    w.at(key).fail("must be a number");
  double x = v.get<double>();
  if (!std::isfinite(x) || x < lo || x > hi) {
    std::ostringstream msg;
    msg << "must be within [" << lo << ", " << hi << "], got " << x;
    w.at(key).fail(msg.str());
  }
  return x;
}

double required_number(const json &obj, const std::string &key, const Where &w, double lo,
                       double hi)
{
  if (!obj.contains(key))
    w.fail("missing key \"" + key + "\"");
  return number(obj, key, w, 0, lo, hi);
}

std::string text(const json &obj, const std::string &key, const Where &w)
{
  const json &v = obj.at(key);
  if (!v.is_string())
    w.at(key).fail("must be a string");
  return v.get<std::string>();
}

Eigen::Vector2d point(const json &v, const Where &w)
{
  if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
    w.fail("must be a ground point [x, y] in metres");
  return {v[0].get<double>(), v[1].get<double>()};
}

cv::Vec3b colour(const json &v, const Where &w)
{
  if (!v.is_array() || v.size() != 3)
    w.fail("must be an RGB colour [r, g, b] with values 0-255");
  cv::Vec3b c;
  for (int i = 0; i < 3; ++i) {
    if (!v[size_t(i)].is_number_integer() || v[size_t(i)].get<int>() < 0 ||
        v[size_t(i)].get<int>() > 255)
      w.fail("must be an RGB colour [r, g, b] with integer values 0-255");
    c[i] = uchar(v[size_t(i)].get<int>());
  }
  return c;
}

// Heading from "heading" (radians) or "heading_deg"; both at once is ambiguous.
std::optional<double> heading(const json &obj, const Where &w)
{
  if (obj.contains("heading") && obj.contains("heading_deg"))
    w.fail("give either \"heading\" (radians) or \"heading_deg\", not both");
  if (obj.contains("heading"))
    return number(obj, "heading", w, 0, -100, 100);
  if (obj.contains("heading_deg"))
    return number(obj, "heading_deg", w, 0, -36000, 36000) * M_PI / 180.0;
  return std::nullopt;
}

std::string resolve(const std::string &base, const std::string &p)
{
  fs::path path(p);
  return (path.is_absolute() ? path : fs::path(base) / path).lexically_normal().string();
}

Camera read_camera(const json &root, const std::string &base, const Where &w)
{
  if (!root.contains("camera"))
    w.fail("missing key \"camera\": a camera file path (relative to the scene file) or an "
           "inline simple form {\"focal_length_px\", \"camera_height_m\", \"tilt_deg\"}");
  const json &cam = root["camera"];
  std::optional<cv::Size> size;
  if (root.contains("resolution")) {
    const json &r = root["resolution"];
    if (!r.is_array() || r.size() != 2 || !r[0].is_number_integer() || !r[1].is_number_integer() ||
        r[0].get<int>() < 16 || r[1].get<int>() < 16 || r[0].get<int>() > 8192 ||
        r[1].get<int>() > 8192)
      w.at("resolution").fail("must be [width, height] in pixels, 16-8192 each");
    size = cv::Size(r[0].get<int>(), r[1].get<int>());
  }
  if (cam.is_string()) {
    std::string path = resolve(base, cam.get<std::string>());
    if (!fs::exists(path))
      w.at("camera").fail("camera file " + path + " does not exist");
    Camera c = Camera::load(path);
    if (size && *size != c.image_size())
      w.at("resolution")
          .fail("is " + std::to_string(size->width) + "x" + std::to_string(size->height) +
                " but the camera file " + path + " is calibrated for " +
                std::to_string(c.image_size().width) + "x" + std::to_string(c.image_size().height) +
                "; remove \"resolution\" or match it");
    return c;
  }
  Where wc = w.at("camera");
  check_keys(cam, wc, {"focal_length_px", "camera_height_m", "tilt_deg", "roll_deg", "pan_deg"});
  if (!size)
    w.fail("an inline camera needs \"resolution\": [width, height]");
  SimpleCameraSpec spec;
  spec.image_width = size->width;
  spec.image_height = size->height;
  spec.focal_length_px = required_number(cam, "focal_length_px", wc, 1, 1e5);
  spec.camera_height_m = required_number(cam, "camera_height_m", wc, 0.01, 1000);
  spec.tilt_deg = required_number(cam, "tilt_deg", wc, -90, 90);
  spec.roll_deg = number(cam, "roll_deg", wc, 0, -180, 180);
  spec.pan_deg = number(cam, "pan_deg", wc, 0, -360, 360);
  try {
    return Camera::from_simple(spec);
  } catch (const std::invalid_argument &e) {
    wc.fail(e.what());
  }
}

// The folders clips are looked up in, in order: the scene's own "mocap_dir", else
// $LOCOMOTION_MOCAP_PATH (colon-separated) and then $LOCOMOTION_SHARED_DIR/mocap (development
// data beside the checkout).
std::vector<std::string> mocap_dirs(const json &root, const std::string &base, const Where &w)
{
  if (root.contains("mocap_dir"))
    return {resolve(base, text(root, "mocap_dir", w))};
  std::vector<std::string> dirs;
  if (const char *path = std::getenv("LOCOMOTION_MOCAP_PATH")) {
    std::string rest = path;
    for (size_t colon; !rest.empty();
         rest = colon == std::string::npos ? "" : rest.substr(colon + 1)) {
      colon = rest.find(':');
      const std::string dir = rest.substr(0, colon);
      if (!dir.empty())
        dirs.push_back(dir);
    }
  }
  if (const char *shared = std::getenv("LOCOMOTION_SHARED_DIR"))
    dirs.push_back((fs::path(shared) / "mocap").string());
  return dirs;
}

SceneSegment read_segment(const json &s, const Where &w, const std::vector<std::string> &mocap)
{
  check_keys(s, w,
             {"mode", "clip", "duration", "speed_scale", "heading", "heading_deg", "waypoints",
              "in_place"});
  SceneSegment seg;
  if (!s.contains("mode"))
    w.fail("missing key \"mode\" (\"walk\", \"run\" or \"stand\")");
  try {
    seg.mode = mode_from_name(text(s, "mode", w).c_str());
  } catch (const std::invalid_argument &e) {
    w.at("mode").fail(e.what());
  }
  seg.duration = required_number(s, "duration", w, 0.04, 36000);
  seg.speed_scale = number(s, "speed_scale", w, 1.0, 0.5, 2.0);
  seg.heading = heading(s, w);
  if (s.contains("waypoints")) {
    const json &wp = s["waypoints"];
    if (!wp.is_array() || wp.empty())
      w.at("waypoints").fail("must be a non-empty list of ground points [[x, y], ...]");
    if (seg.heading)
      w.fail("give either a heading or waypoints, not both");
    for (size_t i = 0; i < wp.size(); ++i)
      seg.waypoints.push_back(point(wp[i], w.at("waypoints").at(i)));
  }
  if (s.contains("in_place")) {
    if (!s["in_place"].is_boolean())
      w.at("in_place").fail("must be true or false");
    seg.in_place = s["in_place"].get<bool>();
    if (seg.in_place && seg.mode == Mode::Stand)
      w.at("in_place").fail("is for walk and run segments (a treadmill); a stand is on the spot");
    if (seg.in_place && (seg.heading || !seg.waypoints.empty()))
      w.fail("a segment in place cannot turn or follow waypoints (the body does not move)");
  }
  if (seg.mode == Mode::Stand && (seg.heading || !seg.waypoints.empty()))
    w.fail("a stand segment cannot turn or follow waypoints (people do not slide on the spot); "
           "give the heading to the segment before or after it");
  std::string clip = s.contains("clip") ? text(s, "clip", w) : default_clip(seg.mode);
  if (fs::path(clip).is_absolute()) {
    seg.clip_path = clip;
    if (!fs::exists(seg.clip_path))
      w.at("clip").fail("BVH clip " + seg.clip_path + " does not exist");
    return seg;
  }
  if (mocap.empty())
    w.fail("clip \"" + clip +
           "\" is relative to the mocap folders, which are unknown: set \"mocap_dir\" in the "
           "scene or LOCOMOTION_MOCAP_PATH (e.g. the repository's data/mocap)");
  std::string searched;
  for (const std::string &dir : mocap) {
    seg.clip_path = resolve(dir, clip);
    if (fs::exists(seg.clip_path))
      return seg;
    searched += (searched.empty() ? "" : ", ") + dir;
  }
  w.at("clip").fail("BVH clip " + clip + " is in none of the mocap folders (" + searched + ")");
  return seg;
}

Clothing read_clothing(const json &c, const Where &w)
{
  check_keys(c, w, {"shirt", "trousers", "skin", "shoes", "hair"});
  Clothing out{{90, 110, 160}, {60, 60, 70}, {205, 160, 130}, {40, 35, 30}, {50, 35, 25}};
  const std::pair<const char *, cv::Vec3b *> parts[] = {{"shirt", &out.shirt},
                                                        {"trousers", &out.trousers},
                                                        {"skin", &out.skin},
                                                        {"shoes", &out.shoes},
                                                        {"hair", &out.hair}};
  for (const auto &[key, field] : parts)
    if (c.contains(key))
      *field = colour(c[key], w.at(key));
  return out;
}

ScenePerson read_person(const json &p, const Where &w, const std::vector<std::string> &mocap)
{
  check_keys(
      p, w,
      {"id", "height", "start_time", "start", "heading", "heading_deg", "clothing", "segments"});
  ScenePerson person;
  if (!p.contains("id") || !p["id"].is_number_integer() || p["id"].get<int>() < 1 ||
      p["id"].get<int>() > 255)
    w.at("id").fail("must be an integer track id 1-255 (it is also the mask label)");
  person.id = p["id"].get<int>();
  person.height = number(p, "height", w, 1.75, 0.5, 2.5);
  person.start_time = number(p, "start_time", w, 0, 0, 36000);
  if (!p.contains("start"))
    w.fail("missing key \"start\": the ground position [x, y] (m) where the person starts");
  person.start = point(p["start"], w.at("start"));
  person.heading = heading(p, w).value_or(0.0);
  if (p.contains("clothing"))
    person.clothing = read_clothing(p["clothing"], w.at("clothing"));
  if (!p.contains("segments") || !p["segments"].is_array() || p["segments"].empty())
    w.at("segments").fail("must be a non-empty list of segments {\"mode\", \"duration\", ...}");
  for (size_t i = 0; i < p["segments"].size(); ++i)
    person.segments.push_back(read_segment(p["segments"][i], w.at("segments").at(i), mocap));
  return person;
}

} // namespace

int Scene::frame_count() const
{
  return int(std::floor(duration * fps + 1e-9));
}

const char *default_clip(Mode mode)
{
  switch (mode) {
  case Mode::Walk:
    return "cmu/07_01_walk.bvh";
  case Mode::Run:
    return "cmu/09_11_run.bvh";
  case Mode::Stand:
    return "cmu/standing_idle.bvh";
  }
  throw std::invalid_argument("default_clip: invalid Mode value " + std::to_string(int(mode)));
}

Scene parse_scene(const std::string &json_text, const std::string &base_dir,
                  const std::string &source)
{
  json root;
  try {
    root = json::parse(json_text);
  } catch (const json::exception &e) { // parse_error, and out_of_range for a number like 1e999
    throw std::runtime_error(source + ": not valid JSON: " + e.what());
  }
  const Where w{source, ""};
  check_keys(root, w,
             {"camera", "resolution", "fps", "duration", "seed", "blend_s", "max_turn_rate_deg",
              "mocap_dir", "background", "degradations", "light", "people", "comment"});
  Scene scene(read_camera(root, base_dir, w));
  scene.source = source;
  scene.fps = number(root, "fps", w, 25, 1, 240);
  scene.duration = required_number(root, "duration", w, 0.04, 36000);
  if (root.contains("seed")) {
    if (!root["seed"].is_number_unsigned())
      w.at("seed").fail("must be a non-negative integer");
    scene.seed = root["seed"].get<std::uint64_t>();
  }
  scene.blend_s = number(root, "blend_s", w, 0.3, 0, 5);
  scene.max_turn_rate = number(root, "max_turn_rate_deg", w, 90, 1, 3600) * M_PI / 180.0;

  if (root.contains("background")) {
    const json &b = root["background"];
    Where wb = w.at("background");
    check_keys(b, wb, {"image", "tile_m"});
    if (b.contains("image")) {
      scene.background.image_path = resolve(base_dir, text(b, "image", wb));
      if (!fs::exists(scene.background.image_path))
        wb.at("image").fail("image " + scene.background.image_path + " does not exist");
    }
    scene.background.tile_m = number(b, "tile_m", wb, 1.0, 0.05, 100);
  }
  if (root.contains("degradations")) {
    const json &d = root["degradations"];
    Where wd = w.at("degradations");
    check_keys(d, wd, {"noise_sigma", "blur_sigma", "jpeg_quality", "flicker", "jitter_px"});
    Degradations &g = scene.degradations;
    g.noise_sigma = number(d, "noise_sigma", wd, 0, 0, 100);
    g.blur_sigma = number(d, "blur_sigma", wd, 0, 0, 20);
    g.jpeg_quality = int(number(d, "jpeg_quality", wd, 95, 1, 100));
    g.flicker = number(d, "flicker", wd, 0, 0, 0.5);
    g.jitter_px = number(d, "jitter_px", wd, 0, 0, 20);
  }
  if (root.contains("light")) {
    const json &l = root["light"];
    Where wl = w.at("light");
    check_keys(l, wl, {"direction", "shadow_strength", "shadow_blur_m"});
    if (l.contains("direction")) {
      const json &d = l["direction"];
      if (!d.is_array() || d.size() != 3 || !d[0].is_number() || !d[1].is_number() ||
          !d[2].is_number() || d[2].get<double>() >= -0.1)
        wl.at("direction").fail("must be [x, y, z] with z < -0.1 (light travelling downwards)");
      scene.light.direction = {d[0].get<double>(), d[1].get<double>(), d[2].get<double>()};
    }
    scene.light.shadow_strength = number(l, "shadow_strength", wl, 0.45, 0, 1);
    scene.light.shadow_blur_m = number(l, "shadow_blur_m", wl, 0.08, 0, 2);
  }

  if (!root.contains("people") || !root["people"].is_array())
    w.at("people").fail("must be a list of people (it may be empty)");
  const std::vector<std::string> mocap = mocap_dirs(root, base_dir, w);
  std::set<int> ids;
  for (size_t i = 0; i < root["people"].size(); ++i) {
    ScenePerson p = read_person(root["people"][i], w.at("people").at(i), mocap);
    if (!ids.insert(p.id).second)
      w.at("people").at(i).at("id").fail("track id " + std::to_string(p.id) +
                                         " is used twice; ids must be unique");
    scene.people.push_back(std::move(p));
  }
  return scene;
}

Scene load_scene(const std::string &path)
{
  std::ifstream in(path);
  if (!in)
    throw std::runtime_error(path + ": cannot open the scene file");
  std::stringstream text;
  text << in.rdbuf();
  return parse_scene(text.str(), fs::absolute(path).parent_path().string(), path);
}

} // namespace locomotion
