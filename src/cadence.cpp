// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/cadence.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace locomotion
{

CadenceMeter::CadenceMeter(int window_frames, int min_frames)
    : window_(window_frames), min_frames_(min_frames)
{
  if (window_frames < 2 || min_frames < 2 || min_frames > window_frames)
    throw std::invalid_argument("CadenceMeter: the window needs at least 2 frames and at least "
                                "min_frames (>= 2), got " +
                                std::to_string(window_frames) + " and " +
                                std::to_string(min_frames));
  step_.assign(size_t(window_), 0.0);
}

double CadenceMeter::push(std::int64_t frame, bool moving, double phi, double fps)
{
  if (!moving || !std::isfinite(phi)) {
    active_ = false;
    return 0;
  }
  if (!active_ || frame != last_frame_ + 1) {
    active_ = true;
    count_ = next_ = kept_ = 0;
    sum_ = 0;
  } else {
    // The shortest way round from the last phase: a person does not turn half a cycle in a frame.
    double step = phi - last_phase_;
    step -= std::round(step);
    // More than a quarter of a cycle is the decision jumping (the legs swapped), not the person
    // moving: it is left out of the rate.
    const double kept = std::abs(step) <= 0.25 ? step : NAN;
    if (count_ == window_ && !std::isnan(step_[size_t(next_)])) { // the oldest step leaves
      sum_ -= step_[size_t(next_)];
      --kept_;
    }
    step_[size_t(next_)] = kept;
    next_ = (next_ + 1) % window_;
    count_ = std::min(count_ + 1, window_);
    if (!std::isnan(kept)) {
      sum_ += kept;
      ++kept_;
    }
  }
  last_frame_ = frame;
  last_phase_ = phi;
  if (kept_ + 1 < min_frames_)
    return 0;
  return std::max(0.0, 120.0 * sum_ / kept_ * fps); // two steps per cycle, 60 s per minute
}

} // namespace locomotion
