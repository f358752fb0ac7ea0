// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/viterbi.hpp"

#include "locomotion/hfsm.hpp"
#include "locomotion/states.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <new>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

// Counts heap allocations so the test can check that a warm push allocates nothing.
static std::atomic<long> g_allocations{0};

void *operator new(std::size_t size)
{
  ++g_allocations;
  if (void *p = std::malloc(size == 0 ? 1 : size))
    return p;
  throw std::bad_alloc();
}
// GCC pairs these free() calls with the replaced operator new it sees inlined into callers and
// warns of a mismatch; the pairing is right here (both sides use malloc/free).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void operator delete(void *p) noexcept
{
  std::free(p);
}
void operator delete(void *p, std::size_t) noexcept
{
  std::free(p);
}
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

using namespace locomotion;

namespace
{

constexpr double kNegInf = -std::numeric_limits<double>::infinity();

double log_sum_exp(const std::vector<double> &v)
{
  double m = kNegInf;
  for (double x : v)
    m = std::max(m, x);
  if (m == kNegInf)
    return kNegInf;
  double s = 0;
  for (double x : v)
    s += std::exp(x - m);
  return m + std::log(s);
}

// A chain as dense log A (-inf where there is no link) plus its predecessor lists.
struct Chain {
  int n = 0;
  std::vector<std::vector<double>> log_a;
  std::vector<double> log_initial;
  std::vector<std::vector<Transition>> predecessors() const
  {
    std::vector<std::vector<Transition>> p(n);
    for (int j = 0; j < n; ++j)
      for (int i = n - 1; i >= 0; --i) // unsorted on purpose: the decoder must not rely on order
        if (log_a[i][j] != kNegInf)
          p[j].push_back({i, log_a[i][j]});
    return p;
  }
};

// Random sparse row-stochastic chain; every state keeps at least one successor.
Chain random_chain(std::mt19937 &rng, int n)
{
  std::uniform_real_distribution<double> u(0.05, 1.0);
  std::bernoulli_distribution link(0.5);
  Chain c;
  c.n = n;
  c.log_a.assign(n, std::vector<double>(n, kNegInf));
  for (int i = 0; i < n; ++i) {
    std::vector<double> w(n, 0);
    bool any = false;
    for (int j = 0; j < n; ++j)
      if (link(rng)) {
        w[j] = u(rng);
        any = true;
      }
    if (!any)
      w[std::uniform_int_distribution<int>(0, n - 1)(rng)] = 1;
    double sum = 0;
    for (double x : w)
      sum += x;
    for (int j = 0; j < n; ++j)
      if (w[j] > 0)
        c.log_a[i][j] = std::log(w[j] / sum);
  }
  c.log_initial.assign(n, 0);
  for (int j = 0; j < n; ++j)
    c.log_initial[j] = j == 0 || link(rng) ? std::log(u(rng)) : kNegInf;
  return c;
}

// Best path, its score, the evidence and the posterior marginals by enumerating every path.
struct BruteForce {
  std::vector<int> best_path;
  double best = kNegInf;
  double evidence = kNegInf;
  std::vector<std::vector<double>> posterior; // [frame][state]
};

BruteForce brute_force(const Chain &c, const std::vector<std::vector<double>> &ll, int frames)
{
  BruteForce out;
  std::vector<int> q(frames, 0);
  std::vector<double> scores;
  std::vector<std::vector<int>> paths;
  for (;;) {
    double s = c.log_initial[q[0]] + ll[0][q[0]];
    for (int t = 1; t < frames; ++t)
      s += c.log_a[q[t - 1]][q[t]] + ll[t][q[t]];
    scores.push_back(s);
    paths.push_back(q);
    if (s > out.best) {
      out.best = s;
      out.best_path = q;
    }
    int t = frames - 1;
    while (t >= 0 && ++q[t] == c.n)
      q[t--] = 0;
    if (t < 0)
      break;
  }
  out.evidence = log_sum_exp(scores);
  out.posterior.assign(frames, std::vector<double>(c.n, 0));
  for (std::size_t k = 0; k < paths.size(); ++k)
    for (int t = 0; t < frames; ++t)
      out.posterior[t][paths[k][t]] += std::exp(scores[k] - out.evidence);
  return out;
}

// Circular distance between two phases (in phases, 16 per cycle).
double phase_distance(double a, double b)
{
  double d = std::fmod(std::fabs(a - b), double(kPhases));
  return std::min(d, kPhases - d);
}

// Likelihoods of a person walking at `rate` phases per frame: Gaussian in the phase distance for
// walk states, a worse match for run, standing fixed; plus noise. Flat (all zero) when `flat`.
class WalkingEvidence
{
public:
  WalkingEvidence(double rate, unsigned seed) : rate_(rate), rng_(seed) {}
  double true_phase(long t) const { return std::fmod(3.3 + rate_ * double(t), double(kPhases)); }
  void frame(long t, bool flat, std::vector<double> &ll)
  {
    ll.assign(kStates, 0);
    if (flat)
      return;
    const double phi = true_phase(t);
    for (int p = 0; p < kPhases; ++p) {
      const double d = phase_distance(p + 0.5, phi);
      const double walk = -d * d / (2 * 0.8 * 0.8);
      ll[state_of(Mode::Walk, p)] = walk + noise_(rng_);
      ll[state_of(Mode::Run, p)] = walk - 1.5 + noise_(rng_);
    }
    ll[kStandState] = -4 + noise_(rng_);
  }

private:
  double rate_;
  std::mt19937 rng_;
  std::normal_distribution<double> noise_{0.0, 0.3};
};

void expect_invalid(const std::function<void()> &f, const std::string &needle)
{
  try {
    f();
    ADD_FAILURE() << "no exception; expected one mentioning \"" << needle << "\"";
  } catch (const std::invalid_argument &e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

} // namespace

TEST(Viterbi, MatchesBruteForceOnRandomChains)
{
  int checked = 0;
  for (unsigned seed = 1; seed <= 24; ++seed) {
    std::mt19937 rng(seed);
    const int n = 3 + int(seed % 2), frames = 5 + int(seed % 3);
    const Chain chain = random_chain(rng, n);
    std::uniform_real_distribution<double> u(-4.0, 0.0);
    std::vector<std::vector<double>> ll(frames, std::vector<double>(n));
    for (auto &row : ll)
      for (double &x : row)
        x = u(rng);

    for (int history : {0, 3, frames}) {
      ViterbiDecoder dec(chain.predecessors(), chain.log_initial, history);
      for (int t = 0; t < frames; ++t) {
        dec.push(ll[t]);
        const BruteForce bf = brute_force(chain, ll, t + 1);
        ASSERT_TRUE(std::isfinite(bf.best)) << "seed " << seed;
        EXPECT_NEAR(dec.best_log_score(), bf.best, 1e-9) << "seed " << seed;
        EXPECT_NEAR(dec.log_evidence(), bf.evidence, 1e-9) << "seed " << seed;
        const int max_lag = history > 0 ? std::min(t, history - 1) : t;
        for (int lag = 0; lag <= max_lag; ++lag) {
          const int f = t - lag;
          const Decision d = dec.decide(lag);
          EXPECT_EQ(d.state, bf.best_path[f])
              << "seed " << seed << " frame " << f << " lag " << lag;
          EXPECT_NEAR(d.confidence, bf.posterior[f][bf.best_path[f]], 1e-9)
              << "seed " << seed << " frame " << f << " lag " << lag;
          ++checked;
        }
        const std::vector<Decision> tail = dec.tail(max_lag + 1);
        for (int k = 0; k <= max_lag; ++k)
          EXPECT_EQ(tail[k].state, bf.best_path[t - max_lag + k]);
      }
      if (history == 0 || history >= frames) {
        const BruteForce bf = brute_force(chain, ll, frames);
        const std::vector<Decision> path = dec.best_path();
        ASSERT_EQ(int(path.size()), frames);
        for (int f = 0; f < frames; ++f) {
          EXPECT_EQ(path[f].state, bf.best_path[f]);
          EXPECT_NEAR(path[f].confidence, bf.posterior[f][bf.best_path[f]], 1e-9);
        }
      } else {
        EXPECT_THROW(dec.best_path(), std::out_of_range);
      }
    }
  }
  EXPECT_GT(checked, 500);
}

TEST(Viterbi, TiesGoToTheLowestStateIndex)
{
  // Two symmetric states with equal evidence: every path has the same score.
  const double h = std::log(0.5);
  ViterbiDecoder dec({{{1, h}, {0, h}}, {{0, h}, {1, h}}}, {h, h}, 0);
  for (int t = 0; t < 4; ++t)
    dec.push(std::vector<double>{-1.0, -1.0});
  for (const Decision &d : dec.best_path()) {
    EXPECT_EQ(d.state, 0);
    EXPECT_NEAR(d.confidence, 0.5, 1e-12);
  }
}

TEST(Viterbi, FixedLagRevisesAnEarlyDecisionThatLaterEvidenceOverturns)
{
  // A (0) only leads to C (2), B (1) only to D (3); C and D keep themselves. Frame 0 slightly
  // favours A, every later frame strongly favours D, so the best whole path starts with B.
  const double l = std::log(1.0), q = std::log(0.25);
  const std::vector<std::vector<Transition>> pred = {{}, {}, {{0, l}, {2, l}}, {{1, l}, {3, l}}};
  const std::vector<double> init = {q, q, q, q};
  const std::vector<double> first = {std::log(0.6), std::log(0.4), kNegInf, kNegInf};
  const std::vector<double> later = {kNegInf, kNegInf, std::log(0.2), std::log(0.8)};
  constexpr int kLag = 3, kFrames = 20;

  ViterbiDecoder whole(pred, init, 0), streaming(pred, init, kLag + 1);
  std::vector<Decision> fixed_lag, filtered;
  for (int t = 0; t < kFrames; ++t) {
    whole.push(t == 0 ? first : later);
    streaming.push(t == 0 ? first : later);
    filtered.push_back(streaming.decide(0));
    if (t >= kLag)
      fixed_lag.push_back(streaming.decide(kLag));
  }
  const std::vector<Decision> best = whole.best_path();
  EXPECT_EQ(best[0].state, 1);
  // The filtered estimate of frame 0 (A, posterior 0.6) differs from the smoothed one.
  EXPECT_EQ(filtered[0].state, 0);
  EXPECT_NEAR(filtered[0].confidence, 0.6, 1e-12);
  for (int f = 0; f + kLag < kFrames; ++f)
    EXPECT_EQ(fixed_lag[f].state, best[f].state) << "frame " << f;
  // P(B at 0 | frames 0..3) = 0.4·0.8³ / (0.6·0.2³ + 0.4·0.8³).
  const double b = 0.4 * std::pow(0.8, 3), a = 0.6 * std::pow(0.2, 3);
  EXPECT_NEAR(fixed_lag[0].confidence, b / (a + b), 1e-12);
  // Flush at EOS: the held frames come out on the whole path too.
  const std::vector<Decision> flush = streaming.tail(kLag + 1);
  for (int k = 0; k <= kLag; ++k)
    EXPECT_EQ(flush[k].state, best[kFrames - 1 - kLag + k].state);
}

TEST(Viterbi, HfsmDecodesAWalkingPersonWithAdvancingPhase)
{
  const Hfsm hfsm(1.1, 0.7, 25);
  const double rate = hfsm.phase_rate(Mode::Walk);
  ASSERT_NEAR(rate, 16 / (1.1 * 25), 1e-12);
  constexpr int kFrames = 400, kLag = 25;
  WalkingEvidence evidence(rate, 7);
  ViterbiDecoder whole(hfsm, 0), streaming(hfsm, kLag + 1);
  std::vector<double> ll;
  std::vector<Decision> lagged;
  for (int t = 0; t < kFrames; ++t) {
    evidence.frame(t, t >= 150 && t < 156, ll);
    whole.push(ll);
    streaming.push(ll);
    if (t >= kLag)
      lagged.push_back(streaming.decide(kLag));
  }
  const std::vector<Decision> path = whole.best_path();
  int walk = 0, close = 0, lag_agrees = 0;
  double advance = 0;
  for (int t = 0; t < kFrames; ++t) {
    walk += mode_of(path[t].state) == Mode::Walk;
    close += phase_distance(phase_of(path[t].state), std::floor(evidence.true_phase(t))) <= 1;
    if (t > 0) {
      int step = phase_of(path[t].state) - phase_of(path[t - 1].state);
      advance += step < -8 ? step + 16 : step;
    }
    if (t + kLag < kFrames)
      lag_agrees += lagged[t].state == path[t].state;
  }
  EXPECT_EQ(walk, kFrames);
  EXPECT_GE(close, kFrames * 97 / 100);
  // Mean phase advance per frame over the sequence follows the walker's.
  EXPECT_NEAR(advance / (kFrames - 1), rate, 0.03 * rate);
  // With a lag of one second the streaming decision is the whole-sequence one almost everywhere.
  EXPECT_GE(lag_agrees, (kFrames - kLag) * 97 / 100);
  std::printf(
      "walk %d/%d, phase within 1: %d, advance/frame %.4f (true %.4f), lag-%d agrees %d/%d\n", walk,
      kFrames, close, advance / (kFrames - 1), rate, kLag, lag_agrees, kFrames - kLag);
}

TEST(Viterbi, LongStreamStaysFiniteAndAllocatesNothing)
{
  const Hfsm hfsm(1.1, 0.7, 25);
  constexpr long kFrames = 100000;
  constexpr int kLag = 25;
  WalkingEvidence evidence(hfsm.phase_rate(Mode::Walk), 11);
  ViterbiDecoder dec(hfsm, kLag + 1);
  std::vector<double> ll(kStates);
  int close = 0, checked = 0;
  long allocations = 0;
  for (long t = 0; t < kFrames; ++t) {
    evidence.frame(t, t % 1000 < 4, ll);
    const long before = g_allocations;
    dec.push(ll);
    const Decision now = dec.decide(0);
    // The lagged decision (a backward pass of kLag frames) on a sample of frames keeps this fast.
    Decision late = now;
    if (t >= kLag && t % 10 == 0)
      late = dec.decide(kLag);
    if (t > 2 * kLag)
      allocations += g_allocations - before;
    ASSERT_TRUE(now.confidence >= 0 && now.confidence <= 1) << "frame " << t;
    if (t >= kLag && t % 90 == 0) {
      ++checked;
      close += phase_distance(phase_of(late.state), std::floor(evidence.true_phase(t - kLag))) <= 1;
    }
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(dec.frames(), int(kFrames));
  EXPECT_TRUE(std::isfinite(dec.best_log_score()));
  EXPECT_TRUE(std::isfinite(dec.log_evidence()));
  EXPECT_GE(dec.log_evidence(), dec.best_log_score());
  EXPECT_GE(close, checked * 95 / 100);
  std::printf("100000 frames: best log score %.3f, log evidence %.3f, lag-%d phase within 1 in "
              "%d/%d sampled frames\n",
              dec.best_log_score(), dec.log_evidence(), kLag, close, checked);
}

TEST(Viterbi, RunningOffsetKeepsTheBestScoreExact)
{
  // The score of the returned path, summed afresh, equals best_log_score over a long sequence.
  const Hfsm hfsm(1.1, 0.7, 25);
  constexpr int kFrames = 20000;
  WalkingEvidence evidence(hfsm.phase_rate(Mode::Walk), 3);
  ViterbiDecoder dec(hfsm, 0);
  std::vector<std::vector<double>> ll(kFrames);
  for (int t = 0; t < kFrames; ++t) {
    evidence.frame(t, false, ll[t]);
    dec.push(ll[t]);
  }
  const std::vector<Decision> path = dec.best_path();
  double score = hfsm.log_initial()[path[0].state] + ll[0][path[0].state];
  for (int t = 1; t < kFrames; ++t)
    score += std::log(hfsm.probability(path[t - 1].state, path[t].state)) + ll[t][path[t].state];
  EXPECT_NEAR(dec.best_log_score(), score, 1e-9 * std::fabs(score));
}

TEST(Viterbi, ResetMatchesAFreshDecoder)
{
  std::mt19937 rng(5);
  const Chain chain = random_chain(rng, 4);
  std::uniform_real_distribution<double> u(-3.0, 0.0);
  auto frames = [&](int count) {
    std::vector<std::vector<double>> ll(count, std::vector<double>(4));
    for (auto &row : ll)
      for (double &x : row)
        x = u(rng);
    return ll;
  };
  const auto first = frames(9), second = frames(7);
  for (int history : {0, 3}) {
    ViterbiDecoder used(chain.predecessors(), chain.log_initial, history);
    ViterbiDecoder fresh(chain.predecessors(), chain.log_initial, history);
    for (const auto &row : first)
      used.push(row);
    used.reset();
    EXPECT_EQ(used.frames(), 0);
    EXPECT_THROW(used.decide(0), std::out_of_range);
    for (const auto &row : second) {
      used.push(row);
      fresh.push(row);
      EXPECT_EQ(used.best_log_score(), fresh.best_log_score());
      EXPECT_EQ(used.log_evidence(), fresh.log_evidence());
      const int n = history > 0 ? std::min(history, used.frames()) : used.frames();
      const auto a = used.tail(n), b = fresh.tail(n);
      for (int k = 0; k < n; ++k) {
        EXPECT_EQ(a[k].state, b[k].state);
        EXPECT_EQ(a[k].confidence, b[k].confidence);
      }
    }
  }
}

// A look-ahead (mark, push provisional frames, decide, rewind) leaves the decoder as if it had
// never happened: the frames pushed afterwards decide as on a decoder that never looked ahead.
TEST(Viterbi, RewindForgetsTheFramesPushedSinceTheMark)
{
  std::mt19937 rng(11);
  const Chain chain = random_chain(rng, 5);
  std::uniform_real_distribution<double> u(-3.0, 0.0);
  auto row = [&] {
    std::vector<double> ll(5);
    for (double &x : ll)
      x = u(rng);
    return ll;
  };
  for (int history : {0, 6}) {
    ViterbiDecoder looked(chain.predecessors(), chain.log_initial, history);
    ViterbiDecoder plain(chain.predecessors(), chain.log_initial, history);
    ViterbiDecoder::Mark mark;
    for (int f = 0; f < 30; ++f) {
      const std::vector<double> ll = row();
      looked.push(ll);
      plain.push(ll);
      looked.mark(mark);
      for (int k = 0; k < 3; ++k)
        looked.push(row());
      EXPECT_EQ(looked.frames(), plain.frames() + 3);
      looked.rewind(mark);
      ASSERT_EQ(looked.frames(), plain.frames());
      EXPECT_EQ(looked.best_log_score(), plain.best_log_score());
      EXPECT_EQ(looked.log_evidence(), plain.log_evidence());
      // Decisions reach back over the history less the 3 look-ahead frames.
      const int reach = history > 0 ? std::min(history - 3, looked.frames()) : looked.frames();
      const auto a = looked.tail(reach), b = plain.tail(reach);
      for (int k = 0; k < reach; ++k) {
        EXPECT_EQ(a[size_t(k)].state, b[size_t(k)].state) << "frame " << f;
        EXPECT_EQ(a[size_t(k)].confidence, b[size_t(k)].confidence);
      }
    }
    // A mark from the future, or of another chain, is refused.
    ViterbiDecoder other(chain.predecessors(), chain.log_initial, history);
    EXPECT_THROW(other.rewind(mark), std::logic_error);
  }
}

TEST(Viterbi, ImpossibleEvidenceCountsAsAFlatFrame)
{
  const double l = 0, q = std::log(0.25);
  const std::vector<std::vector<Transition>> pred = {{}, {}, {{0, l}, {2, l}}, {{1, l}, {3, l}}};
  const std::vector<double> init = {q, q, q, q};
  const std::vector<double> first = {std::log(0.6), std::log(0.4), kNegInf, kNegInf};
  // All -inf, and finite only on A and B, which nothing reaches after frame 0.
  const std::vector<double> none(4, kNegInf), unreachable = {0.0, 0.0, kNegInf, kNegInf};
  for (const auto &bad : {none, unreachable}) {
    ViterbiDecoder dec(pred, init, 0), flat(pred, init, 0);
    dec.push(first);
    flat.push(first);
    dec.push(bad);
    flat.push(std::vector<double>(4, 0.0));
    EXPECT_EQ(dec.impossible_frames(), 1);
    EXPECT_EQ(flat.impossible_frames(), 0);
    EXPECT_EQ(dec.best_log_score(), flat.best_log_score());
    EXPECT_EQ(dec.decide(0).state, flat.decide(0).state);
    EXPECT_EQ(dec.decide(0).confidence, flat.decide(0).confidence);
    EXPECT_FALSE(std::isnan(dec.decide(1).confidence));
  }
  // A chain that dies (state 1 has no successor) cannot continue even on flat evidence.
  ViterbiDecoder dead({{}, {{0, 0.0}}}, {0.0, kNegInf}, 0);
  dead.push(std::vector<double>{0.0, 0.0});
  dead.push(std::vector<double>{0.0, 0.0});
  EXPECT_THROW(dead.push(std::vector<double>{0.0, 0.0}), std::runtime_error);
  EXPECT_EQ(dead.frames(), 2);
  EXPECT_EQ(dead.decide(1).state, 0);
}

TEST(Viterbi, BadInputThrowsWithAClearMessage)
{
  const double h = std::log(0.5);
  const std::vector<std::vector<Transition>> pred = {{{0, h}, {1, h}}, {{0, h}, {1, h}}};
  const std::vector<double> init = {h, h};
  expect_invalid([&] { ViterbiDecoder(pred, init, -1); }, "history");
  expect_invalid([&] { ViterbiDecoder(pred, {h}, 0); }, "2 predecessor lists but 1");
  expect_invalid([&] { ViterbiDecoder({{{2, h}}, {}}, init, 0); }, "predecessors[0][0].from = 2");
  expect_invalid([&] { ViterbiDecoder({{{0, std::nan("")}}, {}}, init, 0); }, "log_p");
  expect_invalid(
      [&] {
        ViterbiDecoder({{{1, h}, {1, h}}, {}}, init, 0);
      },
      "repeats the link 1 -> 0");
  expect_invalid([&] { ViterbiDecoder(pred, {kNegInf, kNegInf}, 0); }, "every state");
  expect_invalid([&] { ViterbiDecoder(pred, {h, std::nan("")}, 0); }, "log_initial[1]");
  expect_invalid([&] { ViterbiDecoder({}, {}, 0); }, "no states");

  ViterbiDecoder dec(pred, init, 2);
  expect_invalid([&] { dec.push(std::vector<double>{0.0}); }, "has 1 log likelihoods");
  expect_invalid([&] { dec.push(std::vector<double>{0.0, std::nan("")}); }, "frame 0, state 1");
  expect_invalid(
      [&] {
        dec.push(std::vector<double>{std::numeric_limits<double>::infinity(), 0.0});
      },
      "frame 0, state 0");
  expect_invalid([&] { dec.push(nullptr); }, "null");
  EXPECT_EQ(dec.frames(), 0);
  EXPECT_THROW(dec.decide(0), std::out_of_range);
  for (int t = 0; t < 3; ++t)
    dec.push(std::vector<double>{0.0, -1.0});
  EXPECT_NO_THROW(dec.decide(1));
  EXPECT_THROW(dec.decide(2), std::out_of_range); // beyond history
  EXPECT_THROW(dec.decide(-1), std::out_of_range);
  EXPECT_THROW(dec.tail(3), std::out_of_range);
  EXPECT_THROW(dec.best_path(), std::out_of_range);
  try {
    dec.decide(2);
  } catch (const std::out_of_range &e) {
    EXPECT_NE(std::string(e.what()).find("history >= lag + 1"), std::string::npos) << e.what();
  }
}
