// SPDX-License-Identifier: LGPL-2.1-or-later
// locomotion-timeline: draws the state timeline of a decoder's JSON Lines output (like the
// paper's Fig. 3), one panel per track, with the ground truth underneath when given.
#include "locomotion/synth_truth.hpp"
#include "locomotion/timeline_plot.hpp"

#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

using namespace locomotion;

namespace
{

constexpr int kUsageError = 2;

const char *const kUsage =
    "usage:\n"
    "  locomotion-timeline DECODED.jsonl -o OUT.png [--truth TRUTH.jsonl] [--track ID]\n"
    "                      [--longest N] [--width PX] [--panel-height PX]\n"
    "      One panel per track: x the frame, y the state 0-32 on bands W1-W16, R1-R16, S; the\n"
    "      decoded state in the track's colour, the true state (the truth person nearest the\n"
    "      track on the ground, within 1 m) as a thin grey line underneath.\n"
    "      --track         only this track id\n"
    "      --longest N     only the N tracks decoded in most frames\n"
    "      --width         image width in pixels (default 1400)\n"
    "      --panel-height  pixels per track panel (default 560)\n";

int usage_error(const std::string &msg)
{
  std::fprintf(stderr, "locomotion-timeline: %s\n%s", msg.c_str(), kUsage);
  return kUsageError;
}

bool parse_int(const char *text, int &value)
{
  char *end = nullptr;
  const long v = std::strtol(text, &end, 10);
  if (*text == '\0' || *end != '\0' || v < -1000000000L || v > 1000000000L)
    return false;
  value = int(v);
  return true;
}

} // namespace

int main(int argc, char **argv)
{
  std::string decoded_path, truth_path, out_path;
  TimelineOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    int value = 0;
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (a == "-o" || a == "--output") {
      if (++i >= argc)
        return usage_error("-o needs an output PNG file");
      out_path = argv[i];
    } else if (a == "--truth") {
      if (++i >= argc)
        return usage_error("--truth needs a truth JSON Lines file");
      truth_path = argv[i];
    } else if (a == "--track") {
      if (++i >= argc || !parse_int(argv[i], value))
        return usage_error("--track needs a track id (an integer)");
      options.track = value;
    } else if (a == "--longest") {
      if (++i >= argc || !parse_int(argv[i], value) || value < 1)
        return usage_error("--longest needs a number of tracks (1 or more)");
      options.longest = value;
    } else if (a == "--width") {
      if (++i >= argc || !parse_int(argv[i], value))
        return usage_error("--width needs a number of pixels");
      options.width = value;
    } else if (a == "--panel-height") {
      if (++i >= argc || !parse_int(argv[i], value))
        return usage_error("--panel-height needs a number of pixels");
      options.panel_height = value;
    } else if (!a.empty() && a[0] == '-') {
      return usage_error("unknown option \"" + a + "\"");
    } else if (decoded_path.empty()) {
      decoded_path = a;
    } else {
      return usage_error("more than one decoded file given (\"" + decoded_path + "\", \"" + a +
                         "\")");
    }
  }
  if (decoded_path.empty())
    return usage_error("missing the decoded JSON Lines file");
  if (out_path.empty())
    return usage_error("missing -o OUT.png");
  try {
    const auto decoded = read_truth(decoded_path);
    const auto truth = truth_path.empty() ? std::vector<TruthFrame>{} : read_truth(truth_path);
    if (!truth_path.empty() && truth.empty())
      throw std::runtime_error(truth_path + ": no frames in the truth file");
    const TimelinePlot plot = plot_timeline(decoded, truth, options);
    if (!cv::imwrite(out_path, plot.image))
      throw std::runtime_error("cannot write '" + out_path +
                               "' (does the folder exist, and does the name end in .png?)");
    std::printf("%s: %zu track panel(s), %d x %d px\n", out_path.c_str(), plot.panels.size(),
                plot.image.cols, plot.image.rows);
  } catch (const std::exception &e) {
    std::fprintf(stderr, "locomotion-timeline: %s (decoded file %s)\n", e.what(),
                 decoded_path.c_str());
    return 1;
  }
  return 0;
}
