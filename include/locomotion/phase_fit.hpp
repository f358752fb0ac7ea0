// SPDX-License-Identifier: LGPL-2.1-or-later
// The optional post-processing of the paper's Sec. 2.4: a linear phase fit per walk/run segment.
#pragma once

#include <vector>

namespace locomotion
{

// Continuous phase and fitted phase rate per frame.
struct PhaseFit {
  // p̂_t in [0, 16), the phase within the frame's mode; 0 for standing.
  std::vector<double> phase;
  // k, phases per frame, of the frame's segment fit; 0 for standing and for short segments.
  std::vector<double> rate;
};

// Per frame: continuous phase p̂_t in [0, 16) from the linear fit of each walk/run segment,
// for decided states (0..32). Standing frames get 0. A segment is a maximal run of one mode
// (walk or run); its phases are unwrapped, fitted p' = k t + b by least squares (Eigen), and
// p̂_t = (k t + b) mod 16. Segments shorter than min_frames keep their decoded phases (as doubles)
// and rate 0.
//
// Unwrapping: the paper adds a cycle whenever p_t < p_{t-1}, which miscounts a decoded phase that
// steps back by one (jitter, not a wrap). Here each step is taken as the circular difference
// nearest to zero: a decrease of more than 8 phases is a wrap forward (+16), an increase of more
// than 8 is a small step back across the origin (-16, e.g. 0 -> 15), anything in [-8, 8] is taken
// as it is.
//
// Throws std::invalid_argument for a state outside 0..32 (naming its frame) or min_frames < 2 (a
// line needs two frames).
//
// window > 0 fits a line per frame through the frames within ±window of it instead of one line
// per segment (the paper's): one stall of the decoded path over a long segment (a cycle lost
// while the legs were hidden) otherwise tilts the whole line; the local fit keeps the linear
// relationship where it holds. Segments of at most 2 window + 1 frames get one line either way.
PhaseFit fit_phases(const std::vector<int> &states, int min_frames = 8, int window = 0);

} // namespace locomotion
