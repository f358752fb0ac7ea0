// SPDX-License-Identifier: LGPL-2.1-or-later
// locomotion-scene: renders a scene file into a video with its camera file and ground truth.
#include "config.h"
#include "locomotion/synth_scene.hpp"
#include "locomotion/synth_writer.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <sstream>
#include <string>
#include <vector>

using namespace locomotion;

namespace
{

constexpr int kUsageError = 2;

const char *const kUsage =
    "usage:\n"
    "  locomotion-scene render SCENE.json -o OUTDIR [--masks] [--png FRAME[,FRAME...]]\n"
    "      Renders people driven by motion capture through the scene's camera and writes\n"
    "      OUTDIR/video.avi (MJPEG), OUTDIR/camera.yml (full form) and OUTDIR/truth.jsonl\n"
    "      (one ground-truth line per frame).\n"
    "      --masks  also OUTDIR/masks/NNNNNN.png: the track id of each pixel, 0 background\n"
    "      --png    also OUTDIR/frame-NNNNNN.png for the listed frames (from 0)\n"
    "      Clips are found in the scene's \"mocap_dir\", else in the folders of\n"
    "      $LOCOMOTION_MOCAP_PATH (colon-separated; default: the CMU clips shipped with\n"
    "      gst-locomotion), then in $LOCOMOTION_SHARED_DIR/mocap.\n";

int usage_error(const std::string &msg)
{
  std::fprintf(stderr, "locomotion-scene: %s\n%s", msg.c_str(), kUsage);
  return kUsageError;
}

bool parse_frames(const std::string &list, std::vector<int> &frames)
{
  std::stringstream in(list);
  std::string item;
  while (std::getline(in, item, ',')) {
    char *end = nullptr;
    long v = std::strtol(item.c_str(), &end, 10);
    if (item.empty() || *end != '\0' || v < 0)
      return false;
    frames.push_back(int(v));
  }
  return !frames.empty();
}

} // namespace

int main(int argc, char **argv)
{
  if (argc >= 2 && (!std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h"))) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (argc < 2)
    return usage_error("missing command");
  // The shipped clips (the source tree's when run from the build tree, else the installed ones).
  if (!std::getenv("LOCOMOTION_MOCAP_PATH"))
    setenv("LOCOMOTION_MOCAP_PATH", LOCOMOTION_SOURCE_DATADIR "/mocap:" LOCOMOTION_DATADIR "/mocap",
           0);
  if (std::strcmp(argv[1], "render") != 0)
    return usage_error(std::string("unknown command \"") + argv[1] + "\"");
  std::string scene_path, outdir;
  RenderOptions options;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-o" || a == "--output") {
      if (++i >= argc)
        return usage_error("-o needs an output folder");
      outdir = argv[i];
    } else if (a == "--masks") {
      options.masks = true;
    } else if (a == "--png") {
      if (++i >= argc || !parse_frames(argv[i], options.png_frames))
        return usage_error("--png needs a comma-separated list of frame numbers");
    } else if (!a.empty() && a[0] == '-') {
      return usage_error("unknown option \"" + a + "\"");
    } else if (scene_path.empty()) {
      scene_path = a;
    } else {
      return usage_error("more than one scene file given (\"" + scene_path + "\", \"" + a + "\")");
    }
  }
  if (scene_path.empty())
    return usage_error("missing SCENE.json");
  if (outdir.empty())
    return usage_error("missing -o OUTDIR");
  try {
    const Scene scene = load_scene(scene_path);
    const RenderReport r = render_scene(scene, outdir, options);
    std::printf("%s: %d frames %dx%d at %g fps, %zu people, rendered in %.2f s -> %s\n",
                scene_path.c_str(), r.frames, scene.camera.image_size().width,
                scene.camera.image_size().height, scene.fps, scene.people.size(), r.seconds,
                outdir.c_str());
  } catch (const std::exception &e) {
    std::fprintf(stderr, "locomotion-scene: %s\n", e.what());
    return 1;
  }
  return 0;
}
