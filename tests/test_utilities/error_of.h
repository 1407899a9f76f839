#pragma once
// The message of the povscan::Error a call throws, for tests that check what bad input is told.

#include <functional>
#include <string>

#include "core/error.h"

namespace povscan::test {

/// The what() of the Error `f` throws, or "no error" if it throws none.
inline std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace povscan::test
