// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/viterbi.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <numeric>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace locomotion
{

namespace
{

constexpr double kNegInf = -std::numeric_limits<double>::infinity();

// Valid log probabilities are finite or -inf (probability 0).
bool is_log_probability(double v)
{
  return !std::isnan(v) && v != std::numeric_limits<double>::infinity();
}

// Lowest index of the maximum (the documented tie rule).
int argmax(const std::vector<double> &v)
{
  return int(std::max_element(v.begin(), v.end()) - v.begin());
}

// log Σ exp(v) over the values, stable; -inf when all are -inf. Written by hand: neither Eigen nor
// OpenCV has a log-sum-exp, and this runs on raw vectors in the per-frame loop.
double log_sum_exp(const std::vector<double> &v)
{
  const double m = *std::max_element(v.begin(), v.end());
  if (m == kNegInf)
    return kNegInf;
  double sum = 0;
  for (double x : v)
    sum += std::exp(x - m);
  return m + std::log(sum);
}

std::vector<std::vector<Transition>> hfsm_predecessors(const Hfsm &hfsm)
{
  std::vector<std::vector<Transition>> out(kStates);
  for (int j = 0; j < kStates; ++j)
    out[j] = hfsm.predecessors(j);
  return out;
}

} // namespace

ViterbiDecoder::ViterbiDecoder(std::vector<std::vector<Transition>> predecessors,
                               std::vector<double> log_initial, int history)
    : states_(int(log_initial.size())), history_(history), predecessors_(std::move(predecessors)),
      log_initial_(std::move(log_initial))
{
  if (history_ < 0)
    throw std::invalid_argument("ViterbiDecoder: history must be >= 0 (0 keeps every frame), got " +
                                std::to_string(history_));
  if (predecessors_.size() != log_initial_.size())
    throw std::invalid_argument("ViterbiDecoder: " + std::to_string(predecessors_.size()) +
                                " predecessor lists but " + std::to_string(log_initial_.size()) +
                                " initial log probabilities; give one of each per state");
  if (states_ == 0)
    throw std::invalid_argument("ViterbiDecoder: the chain has no states");

  successors_.assign(states_, {});
  std::vector<int> seen(states_, -1);
  for (int j = 0; j < states_; ++j) {
    for (std::size_t k = 0; k < predecessors_[j].size(); ++k) {
      const Transition &t = predecessors_[j][k];
      const std::string where =
          "ViterbiDecoder: predecessors[" + std::to_string(j) + "][" + std::to_string(k) + "]";
      if (t.from < 0 || t.from >= states_)
        throw std::invalid_argument(where + ".from = " + std::to_string(t.from) +
                                    " is not a state (0.." + std::to_string(states_ - 1) + ")");
      if (!is_log_probability(t.log_p))
        throw std::invalid_argument(where + ".log_p = " + std::to_string(t.log_p) +
                                    " is not a log probability (finite, or -inf for 0)");
      if (seen[t.from] == j)
        throw std::invalid_argument(where + " repeats the link " + std::to_string(t.from) + " -> " +
                                    std::to_string(j) + "; list each predecessor once");
      seen[t.from] = j;
      successors_[t.from].push_back({j, t.log_p});
    }
  }
  bool possible = false;
  for (int j = 0; j < states_; ++j) {
    if (!is_log_probability(log_initial_[j]))
      throw std::invalid_argument("ViterbiDecoder: log_initial[" + std::to_string(j) +
                                  "] = " + std::to_string(log_initial_[j]) +
                                  " is not a log probability (finite, or -inf for 0)");
    possible = possible || log_initial_[j] != kNegInf;
  }
  if (!possible)
    throw std::invalid_argument("ViterbiDecoder: log_initial is -inf for every state; at least one "
                                "state must be possible at the first frame");

  const std::size_t n = std::size_t(states_);
  delta_.assign(n, kNegInf);
  alpha_.assign(n, kNegInf);
  next_delta_.assign(n, kNegInf);
  next_alpha_.assign(n, kNegInf);
  next_psi_.assign(n, -1);
  flat_.assign(n, 0.0);
  beta_.assign(n, 0.0);
  beta_next_.assign(n, 0.0);
  group_.resize(n);
  std::iota(group_.begin(), group_.end(), 0);
  if (history_ > 0) {
    psi_ring_.assign(std::size_t(history_) * n, -1);
    alpha_ring_.assign(std::size_t(history_) * n, kNegInf);
    likelihood_ring_.assign(std::size_t(history_) * n, 0.0);
  }
}

ViterbiDecoder::ViterbiDecoder(const Hfsm &hfsm, int history)
    : ViterbiDecoder(hfsm_predecessors(hfsm),
                     std::vector<double>(hfsm.log_initial().begin(), hfsm.log_initial().end()),
                     history)
{
  if (states_ != kStates)
    throw std::invalid_argument("ViterbiDecoder: the HFSM has " + std::to_string(states_) +
                                " states, not " + std::to_string(kStates));
  for (int i = 0; i < states_; ++i)
    group_[size_t(i)] = int(mode_of(i));
}

std::size_t ViterbiDecoder::slot(int f) const
{
  return history_ > 0 ? std::size_t(f % history_) : std::size_t(f);
}

bool ViterbiDecoder::advance(const double *ll, double &delta_max, double &alpha_log_sum)
{
  for (int j = 0; j < states_; ++j) {
    if (frames_ == 0) {
      next_delta_[j] = log_initial_[j] + ll[j];
      next_alpha_[j] = log_initial_[j] + ll[j];
      next_psi_[j] = -1;
      continue;
    }
    // δ: max over predecessors, lowest index on ties; α: log-sum-exp over the same links.
    double best = kNegInf, alpha_max = kNegInf;
    int arg = -1;
    for (const Transition &t : predecessors_[j]) {
      const double v = delta_[t.from] + t.log_p;
      if (arg < 0 || v > best || (v == best && t.from < arg)) {
        best = v;
        arg = t.from;
      }
      alpha_max = std::max(alpha_max, alpha_[t.from] + t.log_p);
    }
    double alpha_in = kNegInf;
    if (alpha_max != kNegInf) {
      double sum = 0;
      for (const Transition &t : predecessors_[j])
        sum += std::exp(alpha_[t.from] + t.log_p - alpha_max);
      alpha_in = alpha_max + std::log(sum);
    }
    next_delta_[j] = best + ll[j];
    next_alpha_[j] = alpha_in + ll[j];
    next_psi_[j] = arg;
  }
  delta_max = *std::max_element(next_delta_.begin(), next_delta_.end());
  if (delta_max == kNegInf)
    return false;
  alpha_log_sum = log_sum_exp(next_alpha_);
  for (int j = 0; j < states_; ++j) {
    next_delta_[j] -= delta_max;
    next_alpha_[j] -= alpha_log_sum;
  }
  return true;
}

void ViterbiDecoder::push(const double *log_likelihood)
{
  if (log_likelihood == nullptr)
    throw std::invalid_argument("ViterbiDecoder::push: null likelihood array");
  for (int j = 0; j < states_; ++j)
    if (!is_log_probability(log_likelihood[j]))
      throw std::invalid_argument("ViterbiDecoder::push: frame " + std::to_string(frames_) +
                                  ", state " + std::to_string(j) + ": log likelihood " +
                                  std::to_string(log_likelihood[j]) +
                                  " is not finite or -inf (check the template distance / sigma)");
  if (frames_ == INT_MAX)
    throw std::overflow_error("ViterbiDecoder::push: frame counter full; reset() the decoder");

  double delta_max = 0, alpha_log_sum = 0;
  const double *used = log_likelihood;
  if (!advance(used, delta_max, alpha_log_sum)) {
    used = flat_.data();
    if (!advance(used, delta_max, alpha_log_sum))
      throw std::runtime_error("ViterbiDecoder::push: no path of the chain reaches frame " +
                               std::to_string(frames_) +
                               " (the states possible at the previous frame have no outgoing "
                               "links); every state must have at least one successor");
    ++impossible_frames_;
  }

  const std::size_t n = std::size_t(states_);
  if (history_ == 0) {
    psi_ring_.resize((std::size_t(frames_) + 1) * n);
    alpha_ring_.resize((std::size_t(frames_) + 1) * n);
    likelihood_ring_.resize((std::size_t(frames_) + 1) * n);
  }
  const std::size_t base = slot(frames_) * n;
  std::copy(next_psi_.begin(), next_psi_.end(), psi_ring_.begin() + base);
  std::copy(next_alpha_.begin(), next_alpha_.end(), alpha_ring_.begin() + base);
  std::copy(used, used + n, likelihood_ring_.begin() + base);
  delta_.swap(next_delta_);
  alpha_.swap(next_alpha_);
  delta_offset_ += delta_max;
  alpha_offset_ += alpha_log_sum;
  ++frames_;
}

void ViterbiDecoder::push(const std::vector<double> &log_likelihood)
{
  if (int(log_likelihood.size()) != states_)
    throw std::invalid_argument("ViterbiDecoder::push: frame " + std::to_string(frames_) + " has " +
                                std::to_string(log_likelihood.size()) +
                                " log likelihoods; the chain has " + std::to_string(states_) +
                                " states");
  push(log_likelihood.data());
}

Decision ViterbiDecoder::walk_back(int n, Decision *out) const
{
  const std::size_t ns = std::size_t(states_);
  int state = argmax(delta_);
  std::fill(beta_.begin(), beta_.end(), 0.0);
  Decision last;
  for (int k = 0; k < n; ++k) {
    const int f = frames_ - 1 - k;
    const double *alpha = alpha_ring_.data() + slot(f) * ns;
    // Posterior at f: α_f · β_f normalised.
    double m = kNegInf;
    for (std::size_t i = 0; i < ns; ++i)
      m = std::max(m, alpha[i] + beta_[i]);
    double sum = 0;
    for (std::size_t i = 0; i < ns; ++i)
      sum += std::exp(alpha[i] + beta_[i] - m);
    double group = 0;
    for (std::size_t i = 0; i < ns; ++i)
      if (group_[i] == group_[size_t(state)])
        group += std::exp(alpha[i] + beta_[i] - m);
    last.state = state;
    last.confidence = std::min(1.0, std::exp(alpha[state] + beta_[state] - m) / sum);
    last.group_confidence = std::min(1.0, group / sum);
    if (out != nullptr)
      out[n - 1 - k] = last;
    if (k + 1 == n)
      break;

    // Step back to f - 1: ψ_f gives the best path's state, β_{f-1}(i) = log Σ_j A_ij P(o_f|j)
    // β_f(j).
    state = psi_ring_[slot(f) * ns + std::size_t(state)];
    const double *ll = likelihood_ring_.data() + slot(f) * ns;
    double beta_max = kNegInf;
    for (int i = 0; i < states_; ++i) {
      double bm = kNegInf;
      for (const Transition &t : successors_[i])
        bm = std::max(bm, t.log_p + ll[t.from] + beta_[t.from]);
      double b = kNegInf;
      if (bm != kNegInf) {
        double s = 0;
        for (const Transition &t : successors_[i])
          s += std::exp(t.log_p + ll[t.from] + beta_[t.from] - bm);
        b = bm + std::log(s);
      }
      beta_next_[i] = b;
      beta_max = std::max(beta_max, b);
    }
    // Renormalise β (the posterior is normalised anyway) so long lags do not underflow.
    if (beta_max != kNegInf)
      for (double &b : beta_next_)
        b -= beta_max;
    beta_.swap(beta_next_);
  }
  return last;
}

Decision ViterbiDecoder::decide(int lag) const
{
  if (lag < 0 || lag >= frames_)
    throw std::out_of_range("ViterbiDecoder::decide: lag " + std::to_string(lag) +
                            " needs more than that many frames, and " + std::to_string(frames_) +
                            " were pushed");
  if (history_ > 0 && lag >= history_)
    throw std::out_of_range("ViterbiDecoder::decide: lag " + std::to_string(lag) +
                            " is beyond the history of " + std::to_string(history_) +
                            " frames; construct the decoder with history >= lag + 1");
  return walk_back(lag + 1, nullptr);
}

std::vector<Decision> ViterbiDecoder::tail(int n) const
{
  if (n < 0 || n > frames_)
    throw std::out_of_range("ViterbiDecoder::tail: " + std::to_string(n) + " frames asked, " +
                            std::to_string(frames_) + " pushed");
  if (history_ > 0 && n > history_)
    throw std::out_of_range("ViterbiDecoder::tail: " + std::to_string(n) +
                            " frames asked but only the last " + std::to_string(history_) +
                            " are kept; raise history (0 keeps every frame)");
  std::vector<Decision> out(static_cast<std::size_t>(n));
  if (n > 0)
    walk_back(n, out.data());
  return out;
}

std::vector<Decision> ViterbiDecoder::best_path() const
{
  if (history_ > 0 && frames_ > history_)
    throw std::out_of_range("ViterbiDecoder::best_path: " + std::to_string(frames_) +
                            " frames pushed but only " + std::to_string(history_) +
                            " kept; use history 0 for whole-sequence decoding");
  return tail(frames_);
}

double ViterbiDecoder::best_log_score() const
{
  if (frames_ == 0)
    return kNegInf;
  return delta_offset_ + *std::max_element(delta_.begin(), delta_.end());
}

double ViterbiDecoder::log_evidence() const
{
  if (frames_ == 0)
    return kNegInf;
  return alpha_offset_ + log_sum_exp(alpha_);
}

void ViterbiDecoder::mark(Mark &m) const
{
  m.frames = frames_;
  m.impossible_frames = impossible_frames_;
  m.delta_offset = delta_offset_;
  m.alpha_offset = alpha_offset_;
  m.delta.assign(delta_.begin(), delta_.end());
  m.alpha.assign(alpha_.begin(), alpha_.end());
}

void ViterbiDecoder::rewind(const Mark &m)
{
  if (int(m.delta.size()) != states_ || int(m.alpha.size()) != states_ || m.frames > frames_ ||
      (history_ > 0 && frames_ - m.frames >= history_))
    throw std::logic_error("ViterbiDecoder::rewind: the mark is not of this decoder's past (" +
                           std::to_string(m.frames) + " frames marked, " + std::to_string(frames_) +
                           " pushed, history " + std::to_string(history_) + ")");
  frames_ = m.frames;
  impossible_frames_ = m.impossible_frames;
  delta_offset_ = m.delta_offset;
  alpha_offset_ = m.alpha_offset;
  std::copy(m.delta.begin(), m.delta.end(), delta_.begin());
  std::copy(m.alpha.begin(), m.alpha.end(), alpha_.begin());
  if (history_ == 0) {
    const std::size_t n = std::size_t(frames_) * std::size_t(states_);
    psi_ring_.resize(n);
    alpha_ring_.resize(n);
    likelihood_ring_.resize(n);
  }
}

void ViterbiDecoder::reset()
{
  frames_ = 0;
  impossible_frames_ = 0;
  delta_offset_ = alpha_offset_ = 0;
  std::fill(delta_.begin(), delta_.end(), kNegInf);
  std::fill(alpha_.begin(), alpha_.end(), kNegInf);
  if (history_ == 0) {
    psi_ring_.clear();
    alpha_ring_.clear();
    likelihood_ring_.clear();
  }
}

} // namespace locomotion
