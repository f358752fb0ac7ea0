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
  phase_.assign(size_t(window_), 0.0);
}

double CadenceMeter::push(std::int64_t frame, bool moving, double phi, double fps)
{
  if (!moving || !std::isfinite(phi)) {
    count_ = 0;
    return 0;
  }
  double phase = phi;
  if (count_ > 0 && frame == last_frame_ + 1) {
    // The shortest way round from the last phase: a person does not turn half a cycle in a frame.
    double step = phi - (last_phase_ - std::floor(last_phase_));
    step -= std::round(step);
    phase = last_phase_ + step;
  } else {
    count_ = 0;
    next_ = 0;
  }
  last_frame_ = frame;
  last_phase_ = phase;
  phase_[size_t(next_)] = phase;
  next_ = (next_ + 1) % window_;
  count_ = std::min(count_ + 1, window_);
  if (count_ < min_frames_)
    return 0;
  // Least-squares slope through (k, phase_k), k = 0 oldest .. count_ - 1 newest.
  const int first = (next_ - count_ + window_) % window_;
  const double mean_k = 0.5 * (count_ - 1);
  double mean_p = 0;
  for (int k = 0; k < count_; ++k)
    mean_p += phase_[size_t((first + k) % window_)];
  mean_p /= count_;
  double skk = 0, skp = 0;
  for (int k = 0; k < count_; ++k) {
    const double dk = k - mean_k;
    skk += dk * dk;
    skp += dk * (phase_[size_t((first + k) % window_)] - mean_p);
  }
  const double cycles_per_s = skp / skk * fps;
  return std::max(0.0, 120.0 * cycles_per_s); // two steps per cycle, 60 s per minute
}

} // namespace locomotion
