#include "locomotion/states.hpp"

#include <cstring>
#include <stdexcept>
#include <string>

namespace locomotion
{

const char *mode_name(Mode m)
{
  switch (m) {
  case Mode::Walk:
    return "walk";
  case Mode::Run:
    return "run";
  case Mode::Stand:
    return "stand";
  }
  throw std::invalid_argument("mode_name: invalid Mode value " + std::to_string(int(m)));
}

Mode mode_from_name(const char *name)
{
  if (name == nullptr)
    throw std::invalid_argument(
        "mode_from_name: null name; expected \"walk\", \"run\" or \"stand\"");
  for (Mode m : {Mode::Walk, Mode::Run, Mode::Stand})
    if (std::strcmp(name, mode_name(m)) == 0)
      return m;
  throw std::invalid_argument(std::string("unknown locomotion mode \"") + name +
                              "\"; expected \"walk\", \"run\" or \"stand\"");
}

} // namespace locomotion
