#pragma once
// The tests' one "expect an error" helper: the message of the E that f()
// throws, or kNoError when it throws nothing (so a test can check the
// message names the file, line, key and reason: docs/CONVENTIONS.md).
#include <string>
#include <utility>

namespace shoal::testing {

inline const std::string kNoError = "(no error)";

template <class E, class F>
std::string ErrorOf(F&& f) {
  try {
    std::forward<F>(f)();
  } catch (const E& e) {
    return e.what();
  }
  return kNoError;
}

}  // namespace shoal::testing
