// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/speed_prior.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace locomotion
{

namespace
{

// log of a normal density truncated to [0, inf): the truncation renormalises by P(v >= 0).
double log_truncated_normal(double v, double mean, double sd)
{
  const double z = (v - mean) / sd;
  const double mass_above_zero = 0.5 * std::erfc(-mean / (sd * std::sqrt(2.0)));
  return -0.5 * z * z - std::log(sd * std::sqrt(2 * M_PI)) - std::log(mass_above_zero);
}

} // namespace

SpeedPrior::SpeedPrior(const SpeedPriorParams &params) : params_(params)
{
  const SpeedPriorParams &p = params_;
  if (!(p.walk_sd > 0) || !(p.run_sd > 0) || !(p.tracker_noise_sd > 0))
    throw std::invalid_argument("SpeedPriorParams: walk_sd, run_sd and tracker_noise_sd must be "
                                "positive (m/s)");
  if (!(p.weight >= 0) || !std::isfinite(p.weight))
    throw std::invalid_argument("SpeedPriorParams: weight must be a finite number >= 0, got " +
                                std::to_string(p.weight));
  if (!(p.walk_mean >= 0) || !(p.run_mean >= 0))
    throw std::invalid_argument("SpeedPriorParams: walk_mean and run_mean must be >= 0 m/s");
  walk_sd_ = std::hypot(p.walk_sd, p.tracker_noise_sd);
  run_sd_ = std::hypot(p.run_sd, p.tracker_noise_sd);
}

double SpeedPrior::log_p(Mode mode, double speed_m_s) const
{
  if (!(speed_m_s >= 0))
    throw std::invalid_argument("speed prior: speed must be a non-negative number of m/s, got " +
                                std::to_string(speed_m_s));
  if (!params_.enabled)
    return 0;
  const double w = params_.weight;
  switch (mode) {
  case Mode::Walk:
    return w * log_truncated_normal(speed_m_s, params_.walk_mean, walk_sd_);
  case Mode::Run:
    return w * log_truncated_normal(speed_m_s, params_.run_mean, run_sd_);
  case Mode::Stand:
    return w * log_truncated_normal(speed_m_s, 0.0, params_.tracker_noise_sd);
  }
  throw std::invalid_argument("speed prior: invalid mode " + std::to_string(int(mode)));
}

} // namespace locomotion
