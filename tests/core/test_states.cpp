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
