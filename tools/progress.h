// A one-line progress bar on stderr, drawn only when stderr is a terminal and not --quiet.
#pragma once

#include <chrono>
#include <string>

namespace viaface::tools {

class Progress {
 public:
  Progress(std::string label, bool quiet);
  ~Progress();
  /// `detail` (e.g. "chunk 3/12") is shown after the counts.
  void Update(long done, long total, const std::string& detail = {});
  void Done();

 private:
  std::string label_;
  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace viaface::tools
