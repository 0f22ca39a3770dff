// A one-line progress bar on stderr, drawn only when stderr is a terminal and not --quiet.
#pragma once

#include <chrono>
#include <map>
#include <memory>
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

/// Progress of a job reported as (stage, done, total), e.g. TrainFaceAcoustics or
/// EnsureDefaultAcousticModel: one bar per stage, finished when its stage is.
struct StageProgress {
  bool quiet;
  std::map<std::string, std::unique_ptr<Progress>> bars;
  void operator()(const std::string& stage, int done, int total) {
    auto& bar = bars[stage];
    if (!bar) bar = std::make_unique<Progress>(stage, quiet);
    bar->Update(done, total);
    if (done >= total) bar->Done();
  }
};

}  // namespace viaface::tools
