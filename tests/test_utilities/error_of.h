#pragma once
// The message of the povscan::Error a call throws, for tests of refusals.

#include <gtest/gtest.h>

#include <string>

#include "core/error.h"

namespace povscan::test {

/// Runs `f` and returns the Error's what(); fails the test (and returns "") if nothing is thrown.
template <typename F>
std::string ErrorOf(F f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no povscan::Error thrown";
  return "";
}

}  // namespace povscan::test
