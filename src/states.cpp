// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/states.hpp"

#include <cstring>
#include <stdexcept>
#include <string>

namespace locomotion
{

const char *mode_name(Mode m)
{
  if (int(m) < 0 || int(m) >= kModeCount)
    throw std::invalid_argument("mode_name: invalid Mode value " + std::to_string(int(m)));
  return mode_info(m).name;
}

const char *mode_names_text()
{
  static const std::string text = [] {
    std::string t;
    for (int i = 0; i < kModeCount; ++i)
      t += std::string(i == 0               ? ""
                       : i + 1 < kModeCount ? ", "
                                            : " or ") +
           "\"" + kModes[i].name + "\"";
    return t;
  }();
  return text.c_str();
}

Mode mode_from_name(const char *name)
{
  if (name == nullptr)
    throw std::invalid_argument(std::string("mode_from_name: null name; expected ") +
                                mode_names_text());
  for (const ModeInfo &m : kModes)
    if (std::strcmp(name, m.name) == 0)
      return m.mode;
  throw std::invalid_argument(std::string("unknown locomotion mode \"") + name + "\"; expected " +
                              mode_names_text());
}

} // namespace locomotion
