// Implementation of the always-on invariant check.
#include "worlds/input_error.h"

#include <cstdio>
#include <cstdlib>

namespace aplnav {

void invariant_failed(const char* condition, const char* file, int line) {
  std::fprintf(stderr, "aplnav: internal error: %s failed at %s:%d\n", condition, file, line);
  std::abort();
}

}  // namespace aplnav
