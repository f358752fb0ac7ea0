// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/timeline_plot.hpp"

#include "locomotion/decode_metrics.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <set>
#include <stdexcept>
#include <string>

namespace locomotion
{

namespace
{

// Margins around a panel's plotting area: state labels left, title top, frame ticks bottom.
constexpr int kLeft = 64, kRight = 20, kTop = 36, kBottom = 46;
// Background of each mode's rows, in kModes order: walk, run, stand.
const cv::Scalar kModeBands[] = {{250, 232, 214}, {212, 232, 252}, {214, 244, 214}};
static_assert(std::size(kModeBands) == size_t(kModeCount), "a band colour for every mode");
const cv::Scalar kInk(40, 40, 40), kGrid(200, 200, 200);

// Frames a panel spans, in 64 bits (frame numbers may be anywhere in int's range).
std::int64_t frame_span(const TimelinePanel &p)
{
  return std::int64_t(p.last_frame) - std::int64_t(p.first_frame) + 1;
}

// Column span of a frame in a panel (fractional px).
double column_width(const TimelinePanel &p)
{
  return double(p.plot.width) / double(frame_span(p));
}

double band_height(const TimelinePanel &p)
{
  return double(p.plot.height) / kStates;
}

std::string state_label(int state)
{
  const ModeInfo &m = mode_info(mode_of(state));
  if (!m.cyclic())
    return std::string(1, m.letter);
  return m.letter + std::to_string(phase_of(state) + 1);
}

// A round tick step (1, 2 or 5 times a power of ten) giving about ten ticks over span frames.
std::int64_t tick_step(std::int64_t span)
{
  const double raw = std::max(1.0, double(span) / 10.0);
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * power >= raw)
      return std::max<std::int64_t>(1, std::llround(m * power));
  return std::llround(10 * power);
}

void put_text(cv::Mat &img, const std::string &text, cv::Point at, double scale,
              const cv::Scalar &colour, bool centre_x = false, bool centre_y = false)
{
  int base = 0;
  const cv::Size size = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &base);
  if (centre_x)
    at.x -= size.width / 2;
  if (centre_y)
    at.y += size.height / 2;
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
}

void draw_frame(cv::Mat &img, const TimelinePanel &p)
{
  const double bh = band_height(p);
  for (int s = 0; s < kStates; ++s) {
    const int top = p.plot.y + int(std::lround(p.plot.height - (s + 1) * bh));
    const int bottom = p.plot.y + int(std::lround(p.plot.height - s * bh));
    const Mode m = mode_of(s);
    cv::Scalar c = kModeBands[int(m)];
    if (s % 2 == 1 && mode_info(m).cyclic())
      c = c * 0.94; // alternate rows, so a state can be read off across the plot
    cv::rectangle(img, cv::Point(p.plot.x, top), cv::Point(p.plot.br().x - 1, bottom - 1), c,
                  cv::FILLED);
  }
  // Row labels: every state when the rows are tall enough to read, else every fourth.
  const int every = bh >= 11 ? 1 : bh >= 6 ? 2 : 4;
  const double scale = std::clamp(bh / 30.0, 0.3, 0.45);
  for (int s = 0; s < kStates; ++s)
    if (!mode_info(mode_of(s)).cyclic() || phase_of(s) % every == 0)
      put_text(img, state_label(s), cv::Point(p.plot.x - 34, p.y_of(s)), scale, kInk, false, true);
  // Frame ticks and light grid lines.
  const std::int64_t step = tick_step(frame_span(p));
  const std::int64_t first = p.first_frame, last = p.last_frame;
  const std::int64_t from = (first >= 0 ? (first + step - 1) / step : -(-first / step)) * step;
  for (std::int64_t f = from; f <= last; f += step) {
    const int x = p.x_of(int(f));
    cv::line(img, cv::Point(x, p.plot.y), cv::Point(x, p.plot.br().y - 1), kGrid, 1);
    cv::line(img, cv::Point(x, p.plot.br().y), cv::Point(x, p.plot.br().y + 5), kInk, 1);
    put_text(img, std::to_string(f), cv::Point(x, p.plot.br().y + 20), 0.42, kInk, true);
  }
  // Mode boundaries.
  for (int i = 1; i < kModeCount; ++i) {
    const int s = kModes[i].first_state;
    const int y = p.plot.y + int(std::lround(p.plot.height - s * bh));
    cv::line(img, cv::Point(p.plot.x, y), cv::Point(p.plot.br().x - 1, y), kInk, 1);
  }
  cv::rectangle(img, p.plot, kInk, 1);
  put_text(img, "frame", cv::Point(p.plot.x + p.plot.width / 2, p.plot.br().y + 40), 0.5, kInk,
           true);
  put_text(img, "state", cv::Point(6, p.plot.y - 8), 0.45, kInk);
}

void draw_legend(cv::Mat &img, const TimelinePanel &p, bool with_truth)
{
  const int y = p.plot.y - 14;
  put_text(img, "track " + std::to_string(p.track_id), cv::Point(p.plot.x, y + 4), 0.6, kInk);
  int x = p.plot.x + 150;
  cv::line(img, cv::Point(x, y), cv::Point(x + 24, y), timeline_track_colour(p.track_id), 2);
  put_text(img, "decoded", cv::Point(x + 30, y + 5), 0.45, kInk);
  if (with_truth) {
    x += 120;
    cv::line(img, cv::Point(x, y), cv::Point(x + 24, y), truth_colour(), 1);
    put_text(img, "truth", cv::Point(x + 30, y + 5), 0.45, kInk);
  }
}

// A state per frame drawn as steps: each frame a level segment across its column, joined to the
// next frame's level at the column boundary; gaps (frames without a state) break the line.
void draw_steps(cv::Mat &img, const TimelinePanel &p, const std::map<int, int> &states,
                const cv::Scalar &colour, int thickness)
{
  const double w = column_width(p);
  // In 64 bits: the frame after INT_MAX has a left edge too.
  auto left = [&](std::int64_t f) {
    return p.plot.x + int(std::lround(double(f - p.first_frame) * w));
  };
  for (auto it = states.begin(); it != states.end(); ++it) {
    const std::int64_t f = it->first;
    const int y = p.y_of(it->second);
    const int x0 = left(f), x1 = std::max(x0, left(f + 1) - 1);
    cv::line(img, cv::Point(x0, y), cv::Point(x1, y), colour, thickness, cv::LINE_8);
    const auto next = std::next(it);
    if (next != states.end() && std::int64_t(next->first) == f + 1)
      cv::line(img, cv::Point(x1, y), cv::Point(left(f + 1), p.y_of(next->second)), colour,
               thickness, cv::LINE_8);
  }
}

} // namespace

int TimelinePanel::x_of(int frame) const
{
  return plot.x +
         int(std::floor((double(std::int64_t(frame) - first_frame) + 0.5) * column_width(*this)));
}

int TimelinePanel::y_of(int state) const
{
  return plot.y + int(std::lround(plot.height - (state + 0.5) * band_height(*this)));
}

cv::Scalar timeline_track_colour(int track_id)
{
  // Matplotlib's "tab10" without its grey, in BGR.
  static const cv::Scalar palette[] = {{180, 119, 31},  {14, 127, 255},  {44, 160, 44},
                                       {40, 39, 214},   {189, 103, 148}, {75, 86, 140},
                                       {194, 119, 227}, {34, 189, 188},  {207, 190, 23}};
  constexpr int n = int(sizeof palette / sizeof palette[0]);
  return palette[((track_id % n) + n) % n];
}

cv::Scalar truth_colour()
{
  return {110, 110, 110};
}

TimelinePlot plot_timeline(const std::vector<TruthFrame> &decoded,
                           const std::vector<TruthFrame> &truth, const TimelineOptions &o)
{
  if (decoded.empty())
    throw std::invalid_argument("plot_timeline: the decoded sequence has no frames");
  if (!truth.empty() && truth.size() != decoded.size())
    throw std::invalid_argument("plot_timeline: the truth has " + std::to_string(truth.size()) +
                                " frames but the decoded sequence " +
                                std::to_string(decoded.size()) + "; give the truth of this video");
  const int min_panel = kTop + kBottom + 2 * kStates;
  if (o.width < kLeft + kRight + 100 || o.panel_height < min_panel)
    throw std::invalid_argument("plot_timeline: the image must be at least " +
                                std::to_string(kLeft + kRight + 100) + " px wide and " +
                                std::to_string(min_panel) + " px per panel");
  if (o.width > kTimelineMaxSide || o.panel_height > kTimelineMaxSide)
    throw std::invalid_argument("plot_timeline: " + std::to_string(o.width) + " px wide and " +
                                std::to_string(o.panel_height) +
                                " px per panel is too large; each may be at most " +
                                std::to_string(kTimelineMaxSide) + " px");

  // Per decoded track: its state per frame, and the matched truth's.
  std::map<int, std::map<int, int>> decoded_states, truth_states;
  AssignmentSolver solver;
  for (size_t i = 0; i < decoded.size(); ++i) {
    const TruthFrame &d = decoded[i];
    for (const TruthTrack &t : d.tracks)
      decoded_states[t.id][d.frame] = t.state;
    if (truth.empty())
      continue;
    if (truth[i].frame != d.frame)
      throw std::invalid_argument("plot_timeline: line " + std::to_string(i + 1) + " is frame " +
                                  std::to_string(d.frame) + " decoded but frame " +
                                  std::to_string(truth[i].frame) + " in the truth");
    const std::vector<int> match = match_tracks(truth[i], d, o.match_distance_m, solver);
    for (size_t k = 0; k < match.size(); ++k)
      if (match[k] >= 0)
        truth_states[d.tracks[size_t(match[k])].id][d.frame] = truth[i].tracks[k].state;
  }
  if (decoded_states.empty())
    throw std::invalid_argument("plot_timeline: no tracks in any of the " +
                                std::to_string(decoded.size()) + " decoded frames");
  std::vector<int> ids;
  for (const auto &[id, states] : decoded_states)
    ids.push_back(id);
  if (o.track) {
    if (!decoded_states.count(*o.track)) {
      std::string have;
      for (int id : ids)
        have += (have.empty() ? "" : ", ") + std::to_string(id);
      throw std::invalid_argument("plot_timeline: no track " + std::to_string(*o.track) +
                                  " in the decoded frames; the tracks are " + have);
    }
    ids = {*o.track};
  } else if (o.longest > 0 && int(ids.size()) > o.longest) {
    // Longest first, then by id, so a crowded scene shows the people seen longest.
    std::stable_sort(ids.begin(), ids.end(), [&](int a, int b) {
      return decoded_states[a].size() > decoded_states[b].size();
    });
    ids.resize(size_t(o.longest));
    std::sort(ids.begin(), ids.end());
  }

  // The whole image, checked in 64 bits before anything is allocated.
  const std::int64_t rows = std::int64_t(o.panel_height) * std::int64_t(ids.size());
  if (rows > kTimelineMaxSide || rows * o.width > kTimelineMaxPixels)
    throw std::invalid_argument(
        "plot_timeline: " + std::to_string(ids.size()) + " panels of " +
        std::to_string(o.panel_height) + " px make an image of " + std::to_string(o.width) + " x " +
        std::to_string(rows) + " px, more than the " + std::to_string(kTimelineMaxSide) +
        " px per side and " + std::to_string(kTimelineMaxPixels / 1000000) +
        " megapixels allowed; draw fewer tracks (--longest N, --track ID) or smaller panels "
        "(--panel-height)");
  TimelinePlot plot;
  plot.image = cv::Mat(int(rows), o.width, CV_8UC3, cv::Scalar::all(255));
  for (size_t k = 0; k < ids.size(); ++k) {
    const auto &states = decoded_states[ids[k]];
    TimelinePanel p;
    p.track_id = ids[k];
    p.first_frame = states.begin()->first;
    p.last_frame = states.rbegin()->first;
    p.plot = cv::Rect(kLeft, int(k) * o.panel_height + kTop, o.width - kLeft - kRight,
                      o.panel_height - kTop - kBottom);
    draw_frame(plot.image, p);
    const auto t = truth_states.find(ids[k]);
    if (t != truth_states.end())
      draw_steps(plot.image, p, t->second, truth_colour(), 1);
    draw_steps(plot.image, p, states, timeline_track_colour(p.track_id), 2);
    draw_legend(plot.image, p, !truth.empty());
    plot.panels.push_back(p);
  }
  return plot;
}

} // namespace locomotion
