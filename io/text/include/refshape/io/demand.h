// REFSHAPE_DEMAND(condition): an invariant of the program (not of user input) that must hold in every
// build type, Release included. When it fails the process prints the condition, file and line to
// stderr and aborts: continuing would compute with a broken state. Cheap enough for the tick loop (one
// branch, no allocation). User input is never checked with it: bad input is an io::InputError.
#pragma once

#include <cstdio>
#include <cstdlib>

namespace refshape::io::internal {

[[noreturn]] inline void DemandFailed(const char* condition, const char* file, int line) noexcept {
  std::fprintf(stderr, "refshape: internal error: %s:%d: REFSHAPE_DEMAND(%s) failed\n", file, line,
               condition);
  std::abort();
}

}  // namespace refshape::io::internal

#define REFSHAPE_DEMAND(condition)                                                    \
  do {                                                                                \
    if (!(condition)) ::refshape::io::internal::DemandFailed(#condition, __FILE__, __LINE__); \
  } while (false)
