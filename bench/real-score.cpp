// SPDX-License-Identifier: LGPL-2.1-or-later
// Scores the chain's JSON Lines output on real footage whose truth has only boxes, ids and
// walk/stand labels (the PETS 2009 S2.L1 annotation in ../shared/pets09, see its README): CLEAR
// MOT and IDF1 with boxes matched at IoU >= 0.5 (the MOT Challenge's rule), the walk/stand
// confusion of the matched person-frames, its balanced accuracy, and a reliability table of the
// decoder's confidence (how often a decision of a given confidence is right).
// Usage: locomotion-real-score [--first N] [--last M] [--name NAME] TRUTH.jsonl DECODED.jsonl
//   frames N..M (inclusive) are scored (default: every frame of the truth).
#include <locomotion/synth_truth.hpp>
#include <locomotion/track_metrics.hpp>

#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace
{

using locomotion::Mode;

// A truth frame with the walk/stand label of each track (-1: don't care).
struct LabelledFrame {
  locomotion::TruthFrame frame;
  std::vector<int> label; // 0 walk, 1 stand, -1 none
};

std::map<int, LabelledFrame> read_box_truth(const std::string &path)
{
  std::ifstream in(path);
  if (!in)
    throw std::runtime_error(path + ": cannot be opened");
  std::map<int, LabelledFrame> out;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty())
      continue;
    try {
      const nlohmann::json j = nlohmann::json::parse(line);
      LabelledFrame lf;
      lf.frame.frame = j.at("frame").get<int>();
      for (const auto &t : j.at("tracks")) {
        locomotion::TruthTrack tt;
        tt.id = t.at("id").get<int>();
        const auto &b = t.at("bbox");
        tt.bbox = cv::Rect(
            int(std::lround(b.at(0).get<double>())), int(std::lround(b.at(1).get<double>())),
            int(std::lround(b.at(2).get<double>())), int(std::lround(b.at(3).get<double>())));
        tt.visible = t.value("visibility", 1.0);
        const auto &m = t.at("mode");
        lf.label.push_back(m.is_null() ? -1 : m.get<std::string>() == "stand" ? 1 : 0);
        lf.frame.tracks.push_back(tt);
      }
      out[lf.frame.frame] = std::move(lf);
    } catch (const nlohmann::json::exception &e) {
      throw std::runtime_error(path + ":" + std::to_string(n) + ": " + e.what());
    }
  }
  return out;
}

} // namespace

int main(int argc, char **argv)
{
  int first = 0, last = -1;
  std::string name;
  std::vector<std::string> files;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    if ((arg == "--first" || arg == "--last" || arg == "--name") && a + 1 < argc) {
      const std::string v = argv[++a];
      if (arg == "--name")
        name = v;
      else
        (arg == "--first" ? first : last) = std::stoi(v);
    } else {
      files.push_back(arg);
    }
  }
  if (files.size() != 2) {
    std::fprintf(stderr,
                 "usage: %s [--first N] [--last M] [--name NAME] TRUTH.jsonl DECODED.jsonl\n",
                 argv[0]);
    return 2;
  }
  try {
    const std::map<int, LabelledFrame> truth = read_box_truth(files[0]);
    std::map<int, locomotion::TruthFrame> decoded;
    for (auto &f : locomotion::read_truth(files[1]))
      decoded[f.frame] = f;
    if (truth.empty())
      throw std::runtime_error(files[0] + ": no frames");
    if (last < 0)
      last = truth.rbegin()->first;

    std::vector<locomotion::TruthFrame> t_frames;
    std::vector<std::vector<int>> labels;
    std::vector<std::vector<locomotion::ObservedTrack>> observed;
    std::vector<const locomotion::TruthFrame *> d_frames;
    std::set<int> ids;
    static const locomotion::TruthFrame empty;
    for (int f = first; f <= last; ++f) {
      const auto t = truth.find(f);
      if (t == truth.end())
        throw std::runtime_error(files[0] + ": frame " + std::to_string(f) + " is missing");
      const auto d = decoded.find(f);
      if (d == decoded.end())
        throw std::runtime_error(files[1] + ": frame " + std::to_string(f) +
                                 " is missing (the decoder writes a line per frame)");
      t_frames.push_back(t->second.frame);
      labels.push_back(t->second.label);
      d_frames.push_back(&d->second);
      std::vector<locomotion::ObservedTrack> obs;
      for (const auto &dt : d->second.tracks) {
        locomotion::ObservedTrack o;
        o.id = dt.id;
        o.bbox = cv::Rect2d(dt.bbox);
        obs.push_back(o);
        ids.insert(dt.id);
      }
      observed.push_back(std::move(obs));
    }
    locomotion::TrackingScoreParams p;
    p.match_iou = 0.5;
    locomotion::TrackMatches matches;
    const locomotion::TrackingScores s =
        locomotion::score_tracking(t_frames, observed, p, &matches);

    // [true walk, true stand][decoded walk, run, stand]; reliability bins of 0.1.
    std::array<std::array<int, 3>, 2> confusion{};
    std::array<int, 10> bin_n{}, bin_right{};
    for (size_t k = 0; k < t_frames.size(); ++k)
      for (size_t i = 0; i < matches[k].size(); ++i) {
        const int j = matches[k][i];
        const int label = labels[k][i];
        if (j < 0 || label < 0)
          continue;
        const locomotion::TruthTrack &d = d_frames[k]->tracks[size_t(j)];
        const int col = d.mode == Mode::Walk ? 0 : d.mode == Mode::Run ? 1 : 2;
        ++confusion[size_t(label)][size_t(col)];
        const bool right = (label == 0 && col == 0) || (label == 1 && col == 2);
        const int b = std::clamp(int(d.confidence * 10), 0, 9);
        ++bin_n[size_t(b)];
        bin_right[size_t(b)] += right;
      }
    const int walks = confusion[0][0] + confusion[0][1] + confusion[0][2];
    const int stands = confusion[1][0] + confusion[1][1] + confusion[1][2];
    const double walk_recall = walks ? double(confusion[0][0]) / walks : 0;
    const double stand_recall = stands ? double(confusion[1][2]) / stands : 0;
    const double walk_as_stand = walks ? double(confusion[0][2]) / walks : 0;

    std::printf("| footage | frames | MOTA | IDF1 | IDSW | FN | FP | tracks | walk→walk | "
                "walk→stand | stand→stand | balanced accuracy |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    std::printf(
        "| %s %d–%d | %d | %.3f | %.3f | %d | %d | %d | %zu | %.1f %% | %.1f %% | %.1f %% | "
        "%.3f |\n",
        name.empty() ? "frames" : name.c_str(), first, last, s.frames, s.mota, s.idf1,
        s.id_switches, s.misses, s.false_positives, ids.size(), 100 * walk_recall,
        100 * walk_as_stand, 100 * stand_recall, 0.5 * (walk_recall + stand_recall));
    std::printf(
        "\nwalk/stand confusion of matched person-frames (rows: truth; columns: decoded)\n");
    std::printf("| truth | walk | run | stand |\n|---|---|---|---|\n");
    std::printf("| walk (%d) | %d | %d | %d |\n", walks, confusion[0][0], confusion[0][1],
                confusion[0][2]);
    std::printf("| stand (%d) | %d | %d | %d |\n", stands, confusion[1][0], confusion[1][1],
                confusion[1][2]);
    std::printf("\nreliability: decisions by confidence, and how many were right\n");
    std::printf("| confidence | decisions | right |\n|---|---|---|\n");
    int hi_n = 0, hi_right = 0;
    for (size_t b = 0; b < bin_n.size(); ++b) {
      if (b >= 8) {
        hi_n += bin_n[b];
        hi_right += bin_right[b];
      }
      if (bin_n[b] > 0)
        std::printf("| %.1f–%.1f | %d | %.1f %% |\n", b / 10.0, (b + 1) / 10.0, bin_n[b],
                    100.0 * bin_right[b] / bin_n[b]);
    }
    std::printf("| ≥ 0.8 | %d | %.1f %% |\n", hi_n, hi_n ? 100.0 * hi_right / hi_n : 0.0);
  } catch (const std::exception &e) {
    std::fprintf(stderr, "locomotion-real-score: %s\n", e.what());
    return 1;
  }
  return 0;
}
