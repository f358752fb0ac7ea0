// SPDX-License-Identifier: LGPL-2.1-or-later
// locomotion-decode-score: scores a decoder's JSON Lines output against a scene's ground truth
// and prints one Markdown table row (bench/decode-bench.sh builds its tables from these rows).
#include "locomotion/decode_metrics.hpp"
#include "locomotion/synth_truth.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>

using namespace locomotion;

namespace
{

constexpr int kUsageError = 2;

const char *const kUsage =
    "usage:\n"
    "  locomotion-decode-score TRUTH.jsonl DECODED.jsonl [--fps F] [--label TEXT]\n"
    "      Prints one Markdown table row: label, scored person-frames, mode accuracy %, phase\n"
    "      error median and 90th percentile (phases), exact %, within one and two phases %,\n"
    "      errors of exactly half a cycle (legs swapped), how often decisions of confidence\n"
    "      >= 0.8 had the true mode (and how many there were), unmatched truth frames, and\n"
    "      the confusion matrix as W:w/r/s R:w/r/s S:w/r/s (rows true mode, columns decoded).\n"
    "      --fps    the scene's frame rate (default 25): sets the 0.3 s windows left out around\n"
    "               true mode changes and the first second of every decoded track\n"
    "      --label  the row's first cell (default: DECODED.jsonl's file name)\n"
    "  locomotion-decode-score --header\n"
    "      Prints the table's header and separator rows.\n";

const char *const kHeader =
    "| run | scored | mode % | phase median | phase p90 | exact % | ±1 % | ±2 % | half-cycle | "
    "confidence ≥ 0.8: right % (n) | unmatched | confusion (true W R S: decoded w/r/s) | "
    "cadence within 10 % (n) |\n"
    "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|\n";

// "93.1 (248)", or "–" where the decoded file has no cadence (the truth scored against itself).
std::string cadence_text(const locomotion::DecodeScores &s)
{
  if (s.cadence.count == 0)
    return "–";
  char text[64];
  std::snprintf(text, sizeof text, "%.1f (%d)", 100 * s.cadence.within10, s.cadence.count);
  return text;
}

int usage_error(const std::string &msg)
{
  std::fprintf(stderr, "locomotion-decode-score: %s\n%s", msg.c_str(), kUsage);
  return kUsageError;
}

std::string confusion_text(const DecodeScores &s)
{
  std::string text;
  for (const ModeInfo &t : kModes) {
    const auto &r = s.confusion[size_t(t.mode)];
    text += std::string(int(t.mode) ? " " : "") + t.letter + ":";
    for (int d = 0; d < kModeCount; ++d)
      text += (d ? "/" : "") + std::to_string(r[size_t(d)]);
  }
  return text;
}

} // namespace

int main(int argc, char **argv)
{
  std::string truth_path, decoded_path, label;
  DecodeScoreParams params;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (a == "--header") {
      std::fputs(kHeader, stdout);
      return 0;
    } else if (a == "--fps") {
      if (++i >= argc)
        return usage_error("--fps needs a frame rate");
      char *end = nullptr;
      params.fps = std::strtod(argv[i], &end);
      if (*argv[i] == '\0' || *end != '\0' || !(params.fps > 0) || !std::isfinite(params.fps))
        return usage_error(std::string("--fps must be a positive number, got \"") + argv[i] + "\"");
    } else if (a == "--label") {
      if (++i >= argc)
        return usage_error("--label needs a text");
      label = argv[i];
    } else if (!a.empty() && a[0] == '-') {
      return usage_error("unknown option \"" + a + "\"");
    } else if (truth_path.empty()) {
      truth_path = a;
    } else if (decoded_path.empty()) {
      decoded_path = a;
    } else {
      return usage_error("more than two files given (\"" + a + "\")");
    }
  }
  if (decoded_path.empty())
    return usage_error("give the truth and the decoded JSON Lines files");
  if (label.empty())
    label = decoded_path.substr(decoded_path.find_last_of('/') + 1);
  try {
    const auto truth = read_truth(truth_path);
    const auto decoded = read_truth(decoded_path);
    if (truth.empty())
      throw std::runtime_error(truth_path + ": no frames (is it the scene's truth.jsonl?)");
    if (decoded.empty())
      throw std::runtime_error(decoded_path + ": no frames (did the decoder run to the end?)");
    const DecodeScores s = score_decoding(truth, decoded, params);
    int sure = 0, sure_right = 0;
    for (size_t b = 8; b < s.confidence_count.size(); ++b) {
      sure += s.confidence_count[b];
      sure_right += s.confidence_right[b];
    }
    std::printf(
        "| %s | %d | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f | %d | %.1f (%d) | %d | %s | %s |\n",
        label.c_str(), s.scored, 100 * s.mode_accuracy, s.phase.median, s.phase.p90,
        100 * s.phase.exact, 100 * s.phase.within1, 100 * s.phase.within2, s.phase.half_cycle,
        sure > 0 ? 100.0 * sure_right / sure : 0.0, sure, s.unmatched, confusion_text(s).c_str(),
        cadence_text(s).c_str());
  } catch (const std::exception &e) {
    std::fprintf(stderr, "locomotion-decode-score: %s (truth %s, decoded %s)\n", e.what(),
                 truth_path.c_str(), decoded_path.c_str());
    return 1;
  }
  return 0;
}
