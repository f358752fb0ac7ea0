// SPDX-License-Identifier: LGPL-2.1-or-later
// Cadence (steps per minute) of a decoded walk or run, from how fast its decided phase turns.
#pragma once

#include <cstdint>
#include <vector>

namespace locomotion
{

// Follows one track's decided phases frame by frame and measures the cadence as the slope of a
// least-squares line through the unwrapped phase over the last window of frames (two steps per
// cycle). The phase a Viterbi path decides moves at the person's own rate, not the model's (the
// chain's states may be stayed in or skipped), so the slope is the person's cadence, which on a
// treadmill is what tells a jog from a walk. Keeps its buffer: no allocation per frame.
class CadenceMeter
{
public:
  // window_frames: frames the line runs through (at least 2); min_frames: fewer moving frames
  // in a row than this and the cadence is unknown (0).
  CadenceMeter(int window_frames, int min_frames);

  // The decision for the next frame of the track: moving (walk or run) with phase phi in [0, 1),
  // or not (standing: the window starts again). A frame number that does not follow the last one
  // (the person was lost in between) starts it again too. Returns the cadence in steps per
  // minute at fps frames per second, or 0 while it is unknown.
  double push(std::int64_t frame, bool moving, double phi, double fps);

private:
  int window_, min_frames_;
  std::vector<double> phase_; // unwrapped phase (cycles) of the last frames, a ring
  int count_ = 0, next_ = 0;
  std::int64_t last_frame_ = 0;
  double last_phase_ = 0;
};

} // namespace locomotion
