// InputError: the one exception type for bad user input (files, rules, flags). Its message names
// where the problem is (file, line, field or rule id), what is wrong and what would be right.
#pragma once

#include <stdexcept>
#include <string>

namespace aplnav {

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

// Always-on check of an internal invariant; aborts with file:line (STYLE.md, second tier).
[[noreturn]] void invariant_failed(const char* condition, const char* file, int line);

}  // namespace aplnav

#define APLNAV_DEMAND(condition) \
  ((condition) ? static_cast<void>(0) : ::aplnav::invariant_failed(#condition, __FILE__, __LINE__))
