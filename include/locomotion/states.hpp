// SPDX-License-Identifier: LGPL-2.1-or-later
// States of the hierarchical locomotion model, numbered as the paper (0-15 walk, 16-31 run, 32
// stand), and the one table of its modes that everything else reads them from.
#pragma once

#include <iterator>

namespace locomotion
{
enum class Mode { Walk = 0, Run = 1, Stand = 2 };

// Gait phases of one walking or running cycle.
constexpr int kPhases = 16;

// One mode of locomotion and the states it spans.
struct ModeInfo {
  Mode mode;
  const char *name; // in JSON files, bus messages and command lines
  char letter;      // in labels: W7 is walking, phase 7
  int first_state;  // its states are first_state .. first_state + phases - 1
  int phases;       // of its cycle; 1 for a mode without one (standing)
  constexpr bool cyclic() const { return phases > 1; }
};

// Every mode, in Mode order, which is also state order, the cyclic ones (which have motion
// templates) first. A new mode is a row here, then its data in the model and its tests.
inline constexpr ModeInfo kModes[] = {
    {Mode::Walk, "walk", 'W', 0, kPhases},
    {Mode::Run, "run", 'R', kPhases, kPhases},
    {Mode::Stand, "stand", 'S', 2 * kPhases, 1},
};
constexpr int kModeCount = int(std::size(kModes));

constexpr const ModeInfo &mode_info(Mode m)
{
  return kModes[int(m)];
}

namespace detail
{
constexpr bool modes_are_numbered_in_order()
{
  int next = 0;
  bool cyclic = true;
  for (int i = 0; i < kModeCount; ++i) {
    const ModeInfo &m = kModes[i];
    if (int(m.mode) != i || m.first_state != next || m.phases < 1 || (m.cyclic() && !cyclic))
      return false;
    cyclic = m.cyclic();
    next += m.phases;
  }
  return true;
}
constexpr int cycle_states()
{
  int n = 0;
  for (const ModeInfo &m : kModes)
    n += m.cyclic() ? m.phases : 0;
  return n;
}
} // namespace detail
static_assert(detail::modes_are_numbered_in_order(),
              "kModes: one row per Mode in order, states consecutive, cyclic modes first");

constexpr int kStates = kModes[kModeCount - 1].first_state + kModes[kModeCount - 1].phases;
constexpr int kStandState = mode_info(Mode::Stand).first_state;
// States 0 .. kCycleStates - 1 are the cyclic modes' phases, those with motion templates.
constexpr int kCycleStates = detail::cycle_states();

constexpr int state_of(Mode m, int phase)
{
  return mode_info(m).first_state + (mode_info(m).cyclic() ? phase : 0);
}
constexpr Mode mode_of(int state)
{
  for (const ModeInfo &m : kModes)
    if (state < m.first_state + m.phases)
      return m.mode;
  return kModes[kModeCount - 1].mode;
}
constexpr int phase_of(int state)
{
  return state - mode_info(mode_of(state)).first_state;
}
// "walk", "run", "stand"; throws std::invalid_argument for a value outside Mode.
const char *mode_name(Mode m);
// Parses "walk"/"run"/"stand"; throws std::invalid_argument naming the bad text.
Mode mode_from_name(const char *name);
// The modes' names as a reader is told them: "\"walk\", \"run\" or \"stand\"".
const char *mode_names_text();
} // namespace locomotion
