// The message of the InputError an action throws, or "no error": how a test checks that an error
// names the file, the place and the cause.
#pragma once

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

}  // namespace viaface::testing
