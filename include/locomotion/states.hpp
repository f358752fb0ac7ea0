// States of the hierarchical locomotion model, numbered as the paper (0-15 walk, 16-31 run, 32
// stand).
#pragma once
namespace locomotion
{
enum class Mode { Walk = 0, Run = 1, Stand = 2 };
constexpr int kPhases = 16;
constexpr int kStates = 33;
constexpr int kStandState = 32;
constexpr int state_of(Mode m, int phase)
{
  return m == Mode::Stand ? kStandState : int(m) * kPhases + phase;
}
constexpr Mode mode_of(int state)
{
  return state == kStandState ? Mode::Stand : Mode(state / kPhases);
}
constexpr int phase_of(int state)
{
  return state == kStandState ? 0 : state % kPhases;
}
// "walk", "run", "stand".
const char *mode_name(Mode m);
// Parses "walk"/"run"/"stand"; throws std::invalid_argument naming the bad text.
Mode mode_from_name(const char *name);
} // namespace locomotion
