// What every harness checks: a fuzzed input is either accepted or refused with aplnav's own InputError
// carrying a message. Any other exception (a library's, std::out_of_range, an InternalError from a
// broken invariant), an empty message, a crash, a sanitizer report, a hang (-timeout) or a huge allocation
// (-rss_limit_mb, -malloc_limit_mb) is a finding: the harness aborts and libFuzzer keeps the input.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <typeinfo>

#include "worlds/errors.h"

namespace aplnav::fuzz {

[[noreturn]] inline void finding(const std::string& what) {
  std::fprintf(stderr, "aplnav fuzz finding: %s\n", what.c_str());
  std::abort();
}

// Runs f(); returns true if it returned, false if it refused the input with a proper InputError.
template <class F>
bool accepts(F&& f) {
  try {
    f();
    return true;
  } catch (const InputError& e) {
    if (std::string(e.what()).empty()) finding("an InputError without a message");
    return false;
  } catch (const std::exception& e) {
    finding(std::string("an exception that is not an InputError escaped: ") + typeid(e).name() + ": " + e.what());
  } catch (...) {
    finding("a non-standard exception escaped");
  }
}

inline std::string text(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

}  // namespace aplnav::fuzz
