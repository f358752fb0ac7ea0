// SPDX-License-Identifier: LGPL-2.1-or-later
// Scrolling state-timeline strips, one per track: the decoded state 0-32 over the last frames,
// like the paper's Fig. 3.
#pragma once

#include "locomotion/overlay.hpp"
#include "locomotion/overlay_canvas.hpp"

#include <cstdint>
#include <vector>

namespace locomotion
{

// The recent states of every track present, each in a ring of `length` frames. Tracks absent
// from a frame are dropped, so memory is bounded by the people in view.
class StateTimeline
{
public:
  // length: frames kept per track (at least 2); throws std::invalid_argument otherwise.
  explicit StateTimeline(int length = 100);

  // Frames kept per track; changing it clears the history.
  void set_length(int length);
  int length() const { return length_; }

  // Records one frame: the state (0-32, or -1 when unknown) of each track present in it.
  // ids and states have the same size; tracks not listed are dropped.
  void push_frame(const std::vector<int> &ids, const std::vector<int> &states);

  // Forgets every track (a flush or a new stream).
  void clear() { tracks_.clear(); }

  // Number of tracks with a history.
  int tracks() const { return int(tracks_.size()); }
  // Id of the i-th track, in order of first appearance.
  int track_id(int i) const { return tracks_.at(size_t(i)).id; }
  // State of the i-th track `age` frames ago (0 = the last frame); -1 when unknown or older
  // than the track.
  int state(int i, int age) const;

private:
  struct Track {
    int id = 0;
    std::vector<std::int16_t> ring;
    int head = 0;  // where the next state goes
    int count = 0; // states recorded, up to the ring's size
    bool seen = false;
  };
  int length_;
  std::vector<Track> tracks_;
};

// The strip area: full frame width at the bottom, one strip per track (as many as fit in the
// lower third of the frame), empty when there are no tracks.
cv::Rect timeline_area(cv::Size frame, int tracks, const OverlayStyle &style);

// Height of one strip.
int timeline_strip_height(const OverlayStyle &style);

// Draws the strips into timeline_area(): dark background, lines at the walk/run/stand
// boundaries, each track's states (newest on the right) in its colour, and its id.
void draw_timeline(Canvas &canvas, const StateTimeline &timeline, const OverlayStyle &style,
                   std::string &label);

} // namespace locomotion
