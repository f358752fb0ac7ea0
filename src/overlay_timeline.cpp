// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/overlay_timeline.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace locomotion
{

StateTimeline::StateTimeline(int length) : length_(0)
{
  set_length(length);
}

void StateTimeline::set_length(int length)
{
  if (length < 2)
    throw std::invalid_argument("state timeline: length must be at least 2 frames, got " +
                                std::to_string(length));
  if (length != length_)
    tracks_.clear();
  length_ = length;
}

void StateTimeline::push_frame(const std::vector<int> &ids, const std::vector<int> &states)
{
  if (ids.size() != states.size())
    throw std::invalid_argument("state timeline: " + std::to_string(ids.size()) + " ids but " +
                                std::to_string(states.size()) + " states");
  for (Track &t : tracks_)
    t.seen = false;
  for (size_t k = 0; k < ids.size(); ++k) {
    const int s = states[k];
    if (s < -1 || s >= kStates)
      throw std::invalid_argument("state timeline: state " + std::to_string(s) + " of track " +
                                  std::to_string(ids[k]) + " is not in 0-" +
                                  std::to_string(kStates - 1) + " (or -1 unknown)");
    auto it = std::find_if(tracks_.begin(), tracks_.end(),
                           [&](const Track &t) { return t.id == ids[k]; });
    if (it == tracks_.end()) {
      Track t;
      t.id = ids[k];
      t.ring.assign(size_t(length_), -1);
      tracks_.push_back(std::move(t));
      it = tracks_.end() - 1;
    }
    if (it->seen)
      continue; // a duplicate id in one frame: keep its first state
    it->ring[size_t(it->head)] = std::int16_t(s);
    it->head = (it->head + 1) % length_;
    it->count = std::min(it->count + 1, length_);
    it->seen = true;
  }
  // Erasing (not swapping) keeps the strips of the remaining tracks in place.
  tracks_.erase(
      std::remove_if(tracks_.begin(), tracks_.end(), [](const Track &t) { return !t.seen; }),
      tracks_.end());
}

int StateTimeline::state(int i, int age) const
{
  const Track &t = tracks_.at(size_t(i));
  if (age < 0 || age >= t.count)
    return -1;
  return t.ring[size_t((t.head - 1 - age + 2 * length_) % length_)];
}

int timeline_strip_height(const OverlayStyle &style)
{
  // Room for 33 states at a pixel or more each on small frames, and for the id text.
  return std::max(36, 4 * style.text_height);
}

cv::Rect timeline_area(cv::Size frame, int tracks, const OverlayStyle &style)
{
  const int strip = timeline_strip_height(style);
  const int fit = std::max(0, (frame.height / 3) / strip);
  const int n = std::min(tracks, fit);
  if (n <= 0)
    return {};
  return {0, frame.height - n * strip, frame.width, n * strip};
}

void draw_timeline(Canvas &canvas, const StateTimeline &timeline, const OverlayStyle &style,
                   std::string &label)
{
  const cv::Rect area = timeline_area(canvas.size(), timeline.tracks(), style);
  if (area.empty())
    return;
  const int strip = timeline_strip_height(style);
  const int n = area.height / strip;
  const Rgb background{20, 20, 28}, grid{90, 90, 100};
  canvas.rectangle(cv::Rect2f(area), background, -1);
  const float margin = float(style.padding);
  const float left = float(area.x) + 3.0f * style.text_height; // room for the id
  const float right = float(area.br().x) - margin;
  const float dx = (right - left) / float(timeline.length() - 1);
  for (int i = 0; i < n; ++i) {
    const float top = float(area.y + i * strip) + margin;
    const float bottom = float(area.y + (i + 1) * strip) - margin;
    auto y_of = [&](int s) { return bottom - (bottom - top) * float(s) / float(kStates - 1); };
    // Walk 0-15, run 16-31, stand 32: the boundaries as in Fig. 3's axis.
    for (const ModeInfo &m : kModes)
      canvas.line({left, y_of(m.first_state)}, {right, y_of(m.first_state)}, grid, 1);
    const Rgb colour = track_colour(timeline.track_id(i));
    char id[16];
    std::snprintf(id, sizeof id, "%d", timeline.track_id(i));
    label.assign(id); // reuses label's storage
    canvas.text(label, {float(area.x) + margin, (top + bottom) * 0.5f + style.text_height * 0.5f},
                style.font_scale, style.font_thickness, colour);
    // A long history on a narrow strip: at most one segment per pixel column.
    const int stride = std::max(1, int(std::ceil(1.0f / std::max(dx, 1e-6f))));
    for (int age = 0; age + stride < timeline.length(); age += stride) {
      const int s0 = timeline.state(i, age + stride), s1 = timeline.state(i, age);
      const float x1 = right - dx * float(age), x0 = x1 - dx * float(stride);
      if (s0 >= 0 && s1 >= 0)
        canvas.line({x0, y_of(s0)}, {x1, y_of(s1)}, colour, style.line_width);
      else if (s1 >= 0)
        canvas.circle({x1, y_of(s1)}, style.line_width, colour, -1);
    }
  }
}

} // namespace locomotion
