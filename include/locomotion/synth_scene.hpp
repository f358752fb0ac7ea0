// SPDX-License-Identifier: LGPL-2.1-or-later
// Scene files of the scene generator: camera, timing, background, degradations and people.
//
// A scene file is a JSON object (unknown keys are errors, so typos do not pass silently):
//   "camera": "cam.yml" (relative to the scene file; its size is the frame size) or an inline
//             simple form {"focal_length_px", "camera_height_m", "tilt_deg", "roll_deg"?,
//             "pan_deg"?} with "resolution": [w, h]
//   "fps" (25), "duration" (s, required), "seed" (1), "blend_s" (0.3), "max_turn_rate_deg" (90),
//   "mocap_dir" (else the folders of $LOCOMOTION_MOCAP_PATH, then $LOCOMOTION_SHARED_DIR/mocap),
//   "comment"
//   "background": {"image": "bg.png"} or {"tile_m": 1.0} (procedural; the default)
//   "degradations": {"noise_sigma", "blur_sigma", "jpeg_quality", "flicker", "jitter_px"}
//   "light": {"direction": [x, y, z], "shadow_strength", "shadow_blur_m"}
//   "people": [{"id", "height" (1.75), "start": [x, y], "heading" (rad) or "heading_deg",
//               "start_time" (0), "clothing"?: {"shirt", "trousers", "skin", "shoes", "hair"}
//               as [r, g, b], "segments": [{"mode": "walk"|"run"|"stand", "duration",
//               "clip" (BVH path in the mocap dir; default_clip() otherwise), "speed_scale"
//               (0.5-2, the clip's playback rate), "heading"/"heading_deg" or "waypoints":
//               [[x, y], ...] (not for stand), "in_place" (false; true: on a treadmill, the
//               legs move as in the clip but the body stays on its spot)}]}]
#pragma once

#include "locomotion/camera.hpp"
#include "locomotion/states.hpp"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace locomotion
{

// One stretch of a person's motion: a mode played from a BVH clip for a duration.
struct SceneSegment {
  Mode mode = Mode::Walk;
  std::string clip_path;  // absolute path of the BVH clip
  double duration = 0;    // s
  double speed_scale = 1; // playback rate of the clip (cadence and speed scale together)
  // Direction to turn to (radians from +X towards +Y); unset keeps the current heading.
  std::optional<double> heading;
  // Ground points (m) to walk through in order; after the last one the heading is kept.
  std::vector<Eigen::Vector2d> waypoints;
  // On a treadmill (or walking/running on the spot): the clip's forward root motion is dropped,
  // so the feet in stance slide backwards as on a belt and the ground speed is 0.
  bool in_place = false;
};

// Clothing colours of a person (RGB, 0-255).
struct Clothing {
  cv::Vec3b shirt, trousers, skin, shoes, hair;
};

// A person of the scene: where and when they start, their height and their segments.
struct ScenePerson {
  int id = 1;            // track id in the ground truth (1-255, unique in the scene)
  double height = 1.75;  // stature (m); the clip's skeleton is scaled to it
  double start_time = 0; // s; before it and after the last segment the person is absent
  Eigen::Vector2d start = Eigen::Vector2d::Zero(); // ground position of the hips at start (m)
  double heading = 0;                              // initial heading (radians from +X towards +Y)
  std::optional<Clothing> clothing;                // unset: colours drawn from the scene seed
  std::vector<SceneSegment> segments;
};

// Background: an image file (scaled to the frame) or the procedural ground when path is empty.
struct BackgroundSpec {
  std::string image_path;
  double tile_m = 1.0; // paving tile size of the procedural ground
};

// Image degradations applied after drawing (all off by default).
struct Degradations {
  double noise_sigma = 0; // Gaussian sensor noise, grey levels
  double blur_sigma = 0;  // Gaussian blur, pixels
  int jpeg_quality = 95;  // of the MJPEG video (1-100)
  double flicker = 0;     // brightness gain varies by up to this fraction per frame
  double jitter_px = 0;   // camera shake: the image moves by up to this many pixels
};

// Lighting of the people and their shadows on the ground.
struct LightSpec {
  Eigen::Vector3d direction{0.4, 0.3, -1.0}; // light travel direction (down: negative Z)
  double shadow_strength = 0.45;             // fraction of the background light removed
  double shadow_blur_m = 0.08;               // softness of the shadow edge (m on the ground)
};

// A whole scene as read from a scene file.
struct Scene {
  explicit Scene(Camera cam) : camera(std::move(cam)) {}

  Camera camera;
  std::string source; // scene file, for messages
  double fps = 25;
  double duration = 5; // s
  std::uint64_t seed = 1;
  double blend_s = 0.3;       // pose blend between segments
  double max_turn_rate = 1.5; // rad/s: paths turn no faster than this
  BackgroundSpec background;
  Degradations degradations;
  LightSpec light;
  std::vector<ScenePerson> people;

  int frame_count() const;
};

// Default clip of a mode within the mocap directory (cmu/07_01_walk.bvh, ...).
const char *default_clip(Mode mode);

// Reads a scene file (JSON). Relative camera, background and clip paths resolve against the
// scene file's folder (camera, background) and the mocap directory (clips): the scene's
// "mocap_dir" key (relative to the scene file), or else the first of the colon-separated folders
// of $LOCOMOTION_MOCAP_PATH and then $LOCOMOTION_SHARED_DIR/mocap that holds the clip. Throws
// std::runtime_error naming the file and the key that is wrong.
Scene load_scene(const std::string &path);

// Parses scene JSON text; base_dir resolves relative paths, source names the text in messages.
Scene parse_scene(const std::string &json_text, const std::string &base_dir,
                  const std::string &source);

} // namespace locomotion
