#pragma once
// ROVER_DEMAND(cond): a contract check that is always on, release builds included. A failed
// demand is a bug in rovernav (never bad user input, which throws): it prints the condition and
// its location to stderr and aborts.
//
// nav/demand.h holds the same text: sim/ may not include nav/ (layering), so the two copies are
// guarded by the same macro and whichever is included first wins.
#ifndef ROVER_DEMAND
#include <cstdio>
#include <cstdlib>

namespace rover::internal {
[[noreturn]] inline void DemandFailed(const char* condition, const char* file, int line) {
  std::fprintf(stderr, "rovernav: internal error: demand '%s' failed at %s:%d\n", condition, file,
               line);
  std::abort();
}
}  // namespace rover::internal

#define ROVER_DEMAND(condition)                                                        \
  do {                                                                                 \
    if (!(condition)) ::rover::internal::DemandFailed(#condition, __FILE__, __LINE__); \
  } while (false)
#endif  // ROVER_DEMAND
