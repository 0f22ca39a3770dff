// A one-line progress bar on stderr, drawn only when stderr is a terminal and not --quiet.
#pragma once

#include <chrono>
#include <map>
#include <memory>
#include <mutex>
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

/// The progress of making a default on first use (`what`: "en codex", "en acoustic model"), for
/// the (stage, done, total) callback of EnsureDefaultCodex / EnsureDefaultAcousticModel (safe to
/// call from the builder's threads). On a terminal: a line naming each stage as it starts and a
/// bar within it. Unless quiet, terminal or not: a line when this process waits for another one
/// that is making the same default (stage synth::kWaitingStage), and Report's lines.
class FirstUseProgress {
 public:
  FirstUseProgress(std::string what, bool quiet);
  void operator()(const std::string& stage, int done, int total);
  /// Ends the bar, then says what this run made: "viaface: made the default corpus (first use,
  /// 41 s)" when `corpus_made`, "viaface: made the default en codex (first use, 20 s)" when `made`.
  void Report(bool corpus_made, bool made);

 private:
  using Clock = std::chrono::steady_clock;
  std::mutex lock_;
  std::string what_;
  bool quiet_;
  Progress bar_;
  std::string shown_;             // the stage whose line was printed last (terminal only)
  bool corpus_ready_ = false;     // the corpus stage has finished (so a wait is for `what`)
  Clock::time_point start_, corpus_ready_at_;
};

}  // namespace viaface::tools
