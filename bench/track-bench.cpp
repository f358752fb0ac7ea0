// SPDX-License-Identifier: LGPL-2.1-or-later
// Tracking accuracy of bgsub ! humantrack ! motionflow on rendered scenes with ground truth:
// renders each scene given, runs the chain, and prints per scene MOTA, IDF1, ID switches and the
// median ground-position, speed and height errors (never tune parameters on these scenes).
// Usage: locomotion-track-bench [--bgsub=PROPS] [--humantrack=PROPS] OUT_DIR SCENE.json...
//   PROPS: element properties as on a gst-launch line, e.g. --bgsub="shadow-correlation=0".
// A scene NAME.json with a NAME.chain beside it adds the properties that file gives its elements
// (lines "bgsub: PROPS", "humantrack: PROPS"; # starts a comment), after the options' own.
#include "loco_test_utils.hpp"

#include <gst/gst.h>
#include <locomotion/synth_scene.hpp>
#include <locomotion/synth_truth.hpp>
#include <locomotion/synth_writer.hpp>
#include <locomotion/track_metrics.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

// The properties the scene's .chain file (beside it, if any) gives an element, space-separated.
static std::string chain_props(const std::string &scene, const std::string &element)
{
  std::ifstream in(fs::path(scene).replace_extension(".chain"));
  std::string line, props;
  const std::string key = element + ":";
  while (std::getline(in, line))
    if (line.rfind(key, 0) == 0)
      props += " " + line.substr(key.size());
  return props;
}

int main(int argc, char **argv)
{
  gst_init(&argc, &argv);
  std::string bgsub_props, humantrack_props;
  std::vector<std::string> args;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg.rfind("--bgsub=", 0) == 0)
      bgsub_props = arg.substr(8);
    else if (arg.rfind("--humantrack=", 0) == 0)
      humantrack_props = arg.substr(13);
    else
      args.push_back(arg);
  }
  if (args.size() < 2) {
    std::fprintf(stderr, "usage: %s [--bgsub=PROPS] [--humantrack=PROPS] OUT_DIR SCENE.json...\n",
                 argv[0]);
    return 2;
  }
  std::printf("%-22s %6s %6s %6s %5s %5s %5s %8s %8s %8s %7s\n", "scene", "frames", "MOTA", "IDF1",
              "IDSW", "FN", "FP", "ground_m", "speed_ms", "height_m", "fps");
  int status = 0;
  for (size_t a = 1; a < args.size(); ++a) {
    const std::string name = fs::path(args[a]).stem().string();
    try {
      const locomotion::Scene scene = locomotion::load_scene(args[a]);
      const fs::path dir = fs::path(args[0]) / name;
      fs::create_directories(dir);
      locomotion::render_scene(scene, dir.string());
      const auto truth = locomotion::read_truth((dir / "truth.jsonl").string());
      std::string error;
      const auto t0 = std::chrono::steady_clock::now();
      const auto seen =
          loco_test::run_tracking_chain((dir / "video.avi").string(), (dir / "camera.yml").string(),
                                        humantrack_props + chain_props(args[a], "humantrack"),
                                        error, bgsub_props + chain_props(args[a], "bgsub"));
      const double secs =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (!error.empty() || seen.size() != truth.size())
        throw std::runtime_error("the chain failed: " + error);
      std::vector<std::vector<locomotion::ObservedTrack>> observed;
      for (const auto &f : seen)
        observed.push_back(loco_test::observed_tracks(f));
      locomotion::TrackingScoreParams p;
      p.skip_frames = int(scene.fps); // the background model's first second
      const locomotion::TrackingScores s = locomotion::score_tracking(truth, observed, p);
      std::printf("%-22s %6zu %6.3f %6.3f %5d %5d %5d %8.3f %8.3f %8.3f %7.1f\n", name.c_str(),
                  truth.size(), s.mota, s.idf1, s.id_switches, s.misses, s.false_positives,
                  s.median_ground_error_m, s.median_speed_error_mps, s.median_height_error_m,
                  truth.size() / secs);
    } catch (const std::exception &e) {
      std::fprintf(stderr, "%s: %s\n", name.c_str(), e.what());
      status = 1;
    }
  }
  return status;
}
