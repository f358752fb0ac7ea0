// SPDX-License-Identifier: LGPL-2.1-or-later
// Viterbi decoding of the locomotion chain (paper Sec. 2.3) in the log domain, whole-sequence or
// fixed-lag, with forward-backward posteriors as the confidence of each decision.
#pragma once

#include "locomotion/hfsm.hpp"
#include "locomotion/states.hpp"

#include <cstdint>
#include <vector>

namespace locomotion
{

// A decided state for one frame and how sure the decoder is of it.
struct Decision {
  int state = kStandState;
  // Posterior probability of `state` at that frame given every frame pushed so far
  // (forward-backward over the frames held), in [0, 1].
  double confidence = 0;
  // The same posterior summed over the states of state's group (for the HFSM: its mode, so the
  // probability that the person walks, runs or stands, whatever the phase), >= confidence.
  double group_confidence = 0;
};

// Viterbi over a chain given as predecessor lists (log domain), one per track.
//
// Each push costs O(links) and, once the ring buffers are full (history > 0), allocates nothing.
// δ and the forward sums α are renormalised every frame (their maximum / log-sum is subtracted and
// kept as a running offset), so streams of any length neither overflow nor lose precision.
//
// Ties: the max over predecessors keeps the lowest predecessor index among equal scores, and the
// final argmax keeps the lowest state index, so equal-score paths resolve deterministically.
//
// Confidence: the forward filter α_t(i) = P(q_t = i | o_1..t) runs with δ; decide() and tail()
// run a backward pass β from the newest frame back to the decided frame s and report
// P(q_s = state | o_1..t) ∝ α_s · β_s, normalised. For lag 0 this is the filtered posterior.
//
// Impossible evidence: a frame whose likelihoods leave no path of positive probability (all
// -inf, or finite only where the chain cannot be) is decoded as if it carried no information
// (flat likelihoods, as an occluded frame), and counted in impossible_frames() so callers can
// report it. Only if even flat evidence leaves no path (a state without outgoing links) does push()
// throw std::runtime_error.
//
// Not safe for concurrent calls on one decoder (decide() and tail() use scratch buffers).
class ViterbiDecoder
{
public:
  // predecessors[j]: links into j with log A[from][j]; log_initial[j] = log A_0j.
  // history: frames of back-pointers kept (>= the largest lag asked for + 1); 0 = keep every frame
  // (whole-sequence decoding). Throws std::invalid_argument on inconsistent sizes/negative history,
  // links from unknown states, duplicate links, NaN or +inf log probabilities, or an initial
  // distribution with no possible state.
  ViterbiDecoder(std::vector<std::vector<Transition>> predecessors, std::vector<double> log_initial,
                 int history);
  // The HFSM as the chain; the states of a mode form a group (Decision::group_confidence).
  ViterbiDecoder(const Hfsm &hfsm, int history);

  // Adds frame t: log P(o_t, v_t | q_t = j) for every state j (size = states()). -inf allowed;
  // NaN or +inf → std::invalid_argument naming the frame and state.
  void push(const double *log_likelihood);
  void push(const std::vector<double> &log_likelihood);

  int states() const { return states_; }
  // Frames pushed since construction / reset.
  int frames() const { return frames_; }
  // Frames of history kept (0: all).
  int history() const { return history_; }
  // Frames whose evidence was impossible and was replaced by flat likelihoods (see above).
  int impossible_frames() const { return impossible_frames_; }

  // The state of frame frames()-1-lag on the best path ending at the newest frame (lag 0: the
  // filtered estimate argmax δ_t). Throws std::out_of_range if lag >= frames() or beyond history.
  Decision decide(int lag) const;
  // The last n frames of the best path ending now, oldest first (EOS flush of held frames).
  // Throws std::out_of_range if n > frames() or n > history (history > 0).
  std::vector<Decision> tail(int n) const;
  // The whole best path, oldest first. Needs every frame held: history 0, or no more frames pushed
  // than history; otherwise std::out_of_range.
  std::vector<Decision> best_path() const;
  // log max_Q P(O, Q) of the best path so far (for tests against brute force); -inf before any
  // frame.
  double best_log_score() const;
  // log P(O) = log Σ_Q P(O, Q), the evidence of the frames so far; -inf before any frame.
  double log_evidence() const;

  // Forgets every frame (the chain is kept).
  void reset();

  // The recursion at the newest frame, kept by mark() so that frames pushed after it can be
  // taken back by rewind(): a look-ahead through frames whose evidence is provisional.
  struct Mark {
    int frames = 0, impossible_frames = 0;
    double delta_offset = 0, alpha_offset = 0;
    std::vector<double> delta, alpha;
  };
  // Copies the newest frame's recursion into m (its storage reused: no allocation once warm).
  void mark(Mark &m) const;
  // Forgets the frames pushed since m was marked. With history > 0, at most history - 1 frames
  // may have been pushed since (their ring slots reused the oldest ones'), and a decision then
  // reaches back over the frames kept before the mark less those; throws std::logic_error for a
  // mark of another decoder or from after the newest frame.
  void rewind(const Mark &m);

private:
  // Ring slot of absolute frame f.
  std::size_t slot(int f) const;
  // One forward step of δ, ψ and α into the next_* scratch, renormalised; the removed max of δ and
  // log-sum of α go to the out parameters. False when no state is possible at the new frame.
  bool advance(const double *log_likelihood, double &delta_max, double &alpha_log_sum);
  // Backtracks n frames from the newest and fills out[0..n) oldest first; returns out[0].
  Decision walk_back(int n, Decision *out) const;

  int states_;
  int history_;
  std::vector<std::vector<Transition>> predecessors_;
  // successors_[i]: links out of i (Transition::from holds the successor), for the backward pass.
  std::vector<std::vector<Transition>> successors_;
  std::vector<double> log_initial_;
  // group_[i]: the group of state i (every state its own unless the chain is the HFSM).
  std::vector<int> group_;

  int frames_ = 0;
  int impossible_frames_ = 0;
  // Newest δ and α, renormalised (max δ = 0, log-sum α = 0), and the offsets taken out of them.
  std::vector<double> delta_, alpha_;
  double delta_offset_ = 0, alpha_offset_ = 0;
  // Per held frame (ring of history_ frames, or every frame): back-pointers ψ, normalised α and
  // the likelihoods used (after the impossible-evidence rule).
  std::vector<std::int32_t> psi_ring_;
  std::vector<double> alpha_ring_, likelihood_ring_;
  // Scratch for push() (so a throwing push leaves the decoder unchanged) and the backward pass.
  std::vector<double> next_delta_, next_alpha_, flat_;
  std::vector<std::int32_t> next_psi_;
  mutable std::vector<double> beta_, beta_next_;
};

} // namespace locomotion
