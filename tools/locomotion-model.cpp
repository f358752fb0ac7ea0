// SPDX-License-Identifier: LGPL-2.1-or-later
// locomotion-model: builds the locomotion model from BVH clips, and summarises a model file.
#include "locomotion/model.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

using namespace locomotion;

namespace
{

constexpr int kUsageError = 2;

const char *const kUsage =
    "usage:\n"
    "  locomotion-model build --walk A.bvh [B.bvh ...] --run C.bvh [...] --stand D.bvh [...]\n"
    "                         -o model.json [--samples N] [--attribution TEXT]\n"
    "      Averages the walk and run cycles and the standing frames of the clips.\n"
    "      N: samples per cycle, a multiple of 16 (default 64). TEXT: credit for the data\n"
    "      (default: the CMU acknowledgement).\n"
    "  locomotion-model info model.json\n"
    "      Prints durations, speeds, strides and per-phase knee and hip flexion.\n";

int usage_error(const std::string &msg)
{
  std::fprintf(stderr, "locomotion-model: %s\n%s", msg.c_str(), kUsage);
  return kUsageError;
}

double degrees(double rad)
{
  return rad * 180.0 / M_PI;
}

// The mode an option such as --walk names (--NAME of any mode), or false for another option.
bool mode_option(const std::string &option, Mode &mode)
{
  for (const ModeInfo &m : kModes)
    if (option == std::string("--") + m.name) {
      mode = m.mode;
      return true;
    }
  return false;
}

int build(int argc, char **argv)
{
  std::vector<ModelSource> sources;
  std::string output, attribution = kCmuAttribution;
  int samples = 64;
  bool have[kModeCount] = {};
  Mode current = Mode::Walk;
  bool in_list = false;
  for (int i = 2; i < argc; ++i) {
    std::string a = argv[i];
    if (mode_option(a, current)) {
      in_list = true;
    } else if (a == "-o" || a == "--samples" || a == "--attribution") {
      if (i + 1 >= argc)
        return usage_error(a + " needs a value");
      std::string v = argv[++i];
      if (a == "-o") {
        output = v;
      } else if (a == "--attribution") {
        attribution = v;
      } else {
        char *end = nullptr;
        long n = std::strtol(v.c_str(), &end, 10);
        if (*end != '\0' || n < 16 || n > 1024 || n % 16 != 0)
          return usage_error("--samples must be a multiple of 16 from 16 to 1024, got '" + v + "'");
        samples = int(n);
      }
      in_list = false;
    } else if (!a.empty() && a[0] == '-') {
      return usage_error("unknown option '" + a + "'");
    } else if (!in_list) {
      return usage_error("'" + a + "' is not after --walk, --run or --stand");
    } else {
      sources.push_back({a, current});
      have[int(current)] = true;
    }
  }
  if (output.empty())
    return usage_error("build needs -o model.json");
  for (const ModeInfo &m : kModes)
    if (!have[int(m.mode)])
      return usage_error(std::string("build needs at least one --") + m.name + " clip");
  LocomotionModel model = LocomotionModel::build(sources, attribution, samples);
  model.save(output);
  std::printf("wrote %s: %d walk cycles, %d run cycles, %d standing frames\n", output.c_str(),
              model.sample_count(Mode::Walk), model.sample_count(Mode::Run),
              model.sample_count(Mode::Stand));
  return 0;
}

int info(int argc, char **argv)
{
  if (argc != 3)
    return usage_error("info takes exactly one model file");
  LocomotionModel model = LocomotionModel::load(argv[2]);
  std::printf("model %s\n  height %.3f m, %d samples per cycle\n  attribution: %s\n  sources:",
              argv[2], model.height(), model.samples_per_cycle(), model.attribution().c_str());
  for (const auto &s : model.sources())
    std::printf(" %s", s.c_str());
  std::printf("\n");
  for (const ModeInfo &mi : kModes) {
    if (!mi.cyclic())
      continue;
    const Mode m = mi.mode;
    std::printf("%s: %d cycles, duration %.3f ± %.3f s, stride %.3f ± %.3f m, speed %.3f ± "
                "%.3f m/s\n",
                mode_name(m), model.sample_count(m), model.cycle_duration(m),
                model.cycle_duration_stat(m).std, model.stride_length(m),
                model.stride_length_stat(m).std, model.speed(m), model.speed_stat(m).std);
    std::printf("  phase  knee L/R (deg)  hip L/R (deg)\n");
    for (int ph = 0; ph < mi.phases; ++ph) {
      Pose p = model.phase_pose(m, ph, model.height());
      std::printf("  %5d  %6.1f %6.1f  %6.1f %6.1f\n", ph, degrees(knee_flexion(p, true)),
                  degrees(knee_flexion(p, false)), degrees(hip_flexion(p, true)),
                  degrees(hip_flexion(p, false)));
    }
  }
  Pose s = model.pose(Mode::Stand, 0.0, model.height());
  std::printf("stand: %d frames, root drift %.3f m/s, hips %.3f m, knees %.1f/%.1f deg\n",
              model.sample_count(Mode::Stand), model.speed(Mode::Stand), s[Joint::Hips].z(),
              degrees(knee_flexion(s, true)), degrees(knee_flexion(s, false)));
  return 0;
}

} // namespace

int main(int argc, char **argv)
{
  if (argc < 2)
    return usage_error("missing command");
  std::string cmd = argv[1];
  if (cmd == "-h" || cmd == "--help") {
    std::printf("%s", kUsage);
    return 0;
  }
  try {
    if (cmd == "build")
      return build(argc, argv);
    if (cmd == "info")
      return info(argc, argv);
  } catch (const std::exception &e) {
    std::fprintf(stderr, "locomotion-model: %s\n", e.what());
    return 1;
  }
  return usage_error("unknown command '" + cmd + "'");
}
