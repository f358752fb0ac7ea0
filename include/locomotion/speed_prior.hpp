// SPDX-License-Identifier: LGPL-2.1-or-later
// The speed prior P(v | mode) of the paper's first hierarchy (Sec. 2.1).
#pragma once

#include "locomotion/states.hpp"

namespace locomotion
{

// Documented parameters of P(v | mode); speeds in m/s on the ground plane.
//
// Walking: comfortable gait speed of adults, 1.27-1.46 m/s across age and sex groups with
// between-subject SD about 0.2 m/s (Bohannon 1997, "Comfortable and maximum walking speed of
// adults aged 20-79 years"; the paper cites Bekey 1995 for the same facts).
// Running: recreational running and jogging speeds, most between 2.3 and 4.5 m/s; there is no
// single reference, so the mean and spread are chosen to cover that range (mean 3.2, SD 0.7).
// Standing: a still person, whose measured speed is tracker noise only.
// Walk and run are normal distributions truncated to v >= 0; stand is a half-normal. The measured
// speed also carries tracker noise, added in quadrature to the walk and run spreads.
struct SpeedPriorParams {
  // false: log_p is 0 for every mode (treadmill footage, where the body does not move).
  bool enabled = true;
  double walk_mean = 1.37;
  double walk_sd = 0.2;
  double run_mean = 3.2;
  double run_sd = 0.7;
  // Spread of the speed a tracker measures on a still person (also the stand half-normal's σ).
  double tracker_noise_sd = 0.15;
  // The exponent of P(v | mode) in each frame's likelihood (log_p is multiplied by it). A speed
  // measured over a window of N frames is nearly the same number in N consecutive frames, so at
  // weight 1 one measurement is counted about N times over against the templates' evidence.
  double weight = 1.0;
};

// P(v | mode) for walk, run and stand.
class SpeedPrior
{
public:
  // Throws std::invalid_argument for non-positive spreads, a negative mean or a negative or
  // non-finite weight.
  explicit SpeedPrior(const SpeedPriorParams &params = {});
  // weight × log P(v | mode); 0 when disabled. Throws std::invalid_argument for a negative or NaN
  // speed.
  double log_p(Mode mode, double speed_m_s) const;
  const SpeedPriorParams &params() const { return params_; }

private:
  SpeedPriorParams params_;
  double walk_sd_, run_sd_;
};

} // namespace locomotion
