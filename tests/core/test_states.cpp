// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/states.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

using namespace locomotion;

TEST(States, NumberingFollowsThePaper)
{
  static_assert(state_of(Mode::Walk, 0) == 0 && state_of(Mode::Walk, 15) == 15);
  static_assert(state_of(Mode::Run, 0) == 16 && state_of(Mode::Run, 15) == 31);
  static_assert(state_of(Mode::Stand, 5) == kStandState && kStates == 33);
  for (int s = 0; s < kStates; ++s)
    EXPECT_EQ(state_of(mode_of(s), phase_of(s)), s);
  EXPECT_EQ(mode_of(20), Mode::Run);
  EXPECT_EQ(phase_of(20), 4);
  EXPECT_EQ(phase_of(kStandState), 0);
}

TEST(States, NamesRoundTripAndBadNamesAreNamed)
{
  for (Mode m : {Mode::Walk, Mode::Run, Mode::Stand})
    EXPECT_EQ(mode_from_name(mode_name(m)), m);
  EXPECT_STREQ(mode_name(Mode::Run), "run");
  try {
    mode_from_name("jog");
    ADD_FAILURE() << "\"jog\" was accepted";
  } catch (const std::invalid_argument &e) {
    EXPECT_NE(std::string(e.what()).find("jog"), std::string::npos);
  }
  EXPECT_THROW(mode_from_name(nullptr), std::invalid_argument);
}

// kModes is the one list of the modes: every other count, range and name comes from it.
TEST(States, TheModesTableNumbersEveryState)
{
  static_assert(kModeCount == 3 && kCycleStates == 32);
  static_assert(mode_info(Mode::Run).first_state == 16 && mode_info(Mode::Stand).phases == 1);
  int states = 0;
  for (const ModeInfo &m : kModes) {
    SCOPED_TRACE(m.name);
    EXPECT_EQ(&mode_info(m.mode), &m);
    EXPECT_STREQ(mode_name(m.mode), m.name);
    EXPECT_EQ(mode_from_name(m.name), m.mode);
    EXPECT_EQ(m.cyclic(), m.phases == kPhases);
    for (int p = 0; p < m.phases; ++p) {
      EXPECT_EQ(state_of(m.mode, p), m.first_state + p);
      EXPECT_EQ(mode_of(m.first_state + p), m.mode);
      EXPECT_EQ(phase_of(m.first_state + p), p);
    }
    for (const ModeInfo &other : kModes)
      if (&other != &m) {
        EXPECT_STRNE(other.name, m.name);
        EXPECT_NE(other.letter, m.letter);
      }
    states += m.phases;
  }
  EXPECT_EQ(states, kStates);
  EXPECT_STREQ(mode_names_text(), "\"walk\", \"run\" or \"stand\"");
  EXPECT_THROW(mode_name(Mode(kModeCount)), std::invalid_argument);
  try {
    mode_from_name("jog");
  } catch (const std::invalid_argument &e) {
    EXPECT_NE(std::string(e.what()).find("\"walk\", \"run\" or \"stand\""), std::string::npos)
        << e.what();
  }
}
