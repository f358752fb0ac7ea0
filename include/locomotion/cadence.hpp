// SPDX-License-Identifier: LGPL-2.1-or-later
// Cadence (steps per minute) of a decoded walk or run, from how fast its decided phase turns.
#pragma once

#include <cstdint>
#include <vector>

namespace locomotion
{

// Follows one track's decided phases frame by frame and measures the cadence as the mean advance
// of the phase per frame over the last window of frames (two steps per cycle), leaving out jumps
// of more than a quarter of a cycle: those are the decision swapping the legs, not the person
// moving, and one of them would tilt a line through the phases by half a cycle over the window.
// The phase a Viterbi path decides moves at the person's own rate, not the model's (the chain's
// states may be stayed in or skipped), so the rate is the person's cadence, which on a treadmill
// is what tells a jog from a walk. Keeps its buffer: no allocation per frame.
class CadenceMeter
{
public:
  // window_frames: frames whose steps are averaged (at least 2); min_frames: fewer moving frames
  // in a row than this (jumps not counted) and the cadence is unknown (0).
  CadenceMeter(int window_frames, int min_frames);

  // The decision for the next frame of the track: moving (walk or run) with phase phi in [0, 1),
  // or not (standing: the window starts again). A frame number that does not follow the last one
  // (the person was lost in between) starts it again too. Returns the cadence in steps per
  // minute at fps frames per second, or 0 while it is unknown.
  double push(std::int64_t frame, bool moving, double phi, double fps);

private:
  int window_, min_frames_;
  std::vector<double> step_; // phase advance (cycles) into each of the last frames, a ring; NaN
                             // for a jump
  int count_ = 0, next_ = 0, kept_ = 0; // steps in the ring, the next slot, steps not NaN
  double sum_ = 0;                      // of the kept steps
  bool active_ = false;                 // in a stretch of moving frames
  std::int64_t last_frame_ = 0;
  double last_phase_ = 0;
};

} // namespace locomotion
