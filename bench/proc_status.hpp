// SPDX-License-Identifier: LGPL-2.1-or-later
// This process's memory as the kernel counts it, for the soak and crowd benchmarks.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace loco_bench
{

// A kB figure of /proc/self/status by its key (VmRSS: resident now; VmHWM: peak resident), or
// -1 where there is none. Read by hand: no library reads one line of procfs more simply.
inline long status_kb(const char *key)
{
  FILE *f = std::fopen("/proc/self/status", "r");
  if (!f)
    return -1;
  char line[256];
  long kb = -1;
  const size_t n = std::strlen(key);
  while (std::fgets(line, sizeof line, f))
    if (std::strncmp(line, key, n) == 0 && line[n] == ':') {
      kb = std::strtol(line + n + 1, nullptr, 10);
      break;
    }
  std::fclose(f);
  return kb;
}

} // namespace loco_bench
