// Helpers the front end's tests share: phone sequences as text, and the InputError an action throws.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "error_of.h"
#include "viaface/base/error.h"
#include "viaface/frontend/speech.h"

namespace viaface::frontend {

inline std::string Joined(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "" : " ") + s;
  return out;
}

inline std::vector<std::string> Names(const std::vector<frontend::PhoneSegment>& segments) {
  std::vector<std::string> names;
  for (const frontend::PhoneSegment& s : segments) names.push_back(s.phone);
  return names;
}

/// Whether `needle` (space-separated phones) occurs as a run in `phones`.
inline bool HasRun(const std::vector<std::string>& phones, const std::string& needle) {
  std::string haystack = " ", run = " ";
  haystack.append(Joined(phones)).append(" ");
  run.append(needle).append(" ");
  return haystack.find(run) != std::string::npos;
}

inline int Count(const std::vector<std::string>& phones, const std::string& phone) {
  return static_cast<int>(std::count(phones.begin(), phones.end(), phone));
}

}  // namespace viaface::frontend
