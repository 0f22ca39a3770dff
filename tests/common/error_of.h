// The message of the InputError an action throws, or "no error": how a test checks that an error
// names the file, the place and the cause.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "viaface/base/error.h"

namespace viaface::testing {

template <class F>
std::string ErrorOf(F&& action) {
  try {
    action();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

/// The InputError an action throws, for checks of its parts (place(), cause()); fails the test
/// when it throws none.
template <class F>
InputError ThrownError(F&& action) {
  try {
    action();
  } catch (const InputError& error) {
    return error;
  }
  ADD_FAILURE() << "no InputError";
  return InputError("", "", "");
}

}  // namespace viaface::testing
