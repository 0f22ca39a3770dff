// The project's two exception types, caught once in tools/: InputError for failures the caller
// cannot prevent (bad files, bad data, I/O; exit 1) and UsageError for a command line that asks
// for something impossible (exit 2). They live in namespace viaface, not viaface::base, because
// every library throws them and the CLI catches them by these names.
#pragma once

#include <stdexcept>
#include <string>

namespace viaface {

/// An input or environment failure. what() reads "FILE: PLACE: CAUSE" (parts left out
/// when empty), e.g. "take1.csv: line 12: column 'LLIP.x' is not a number".
class InputError : public std::runtime_error {
 public:
  InputError(std::string file, std::string place, std::string cause);
  explicit InputError(std::string cause) : InputError("", "", std::move(cause)) {}

  const std::string& file() const { return file_; }
  const std::string& place() const { return place_; }
  const std::string& cause() const { return cause_; }

 private:
  std::string file_, place_, cause_;
};

/// A usage error: the command line asks for something that cannot be done (exit 2).
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace viaface
