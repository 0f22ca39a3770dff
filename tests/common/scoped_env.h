// An environment variable set (or unset) for one scope, the old value restored after it: how a
// test tries the lookups that read VIAFACE_ASSETS, VIAFACE_CACHE, HOME and the like.
#pragma once

#include <cstdlib>
#include <optional>
#include <string>

namespace viaface::testing {

class ScopedEnv {
 public:
  /// value null: unset.
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    if (value) ::setenv(name, value, 1);
    else ::unsetenv(name);
  }
  ~ScopedEnv() {
    if (old_) ::setenv(name_, old_->c_str(), 1);
    else ::unsetenv(name_);
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* name_;
  std::optional<std::string> old_;
};

}  // namespace viaface::testing
