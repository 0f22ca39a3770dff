#include "progress.h"

#include <unistd.h>

#include <cstdio>

#include "viaface/synth/corpus_simulation.h"

namespace viaface::tools {

Progress::Progress(std::string label, bool quiet)
    : label_(std::move(label)), enabled_(!quiet && ::isatty(STDERR_FILENO)) {
  start_ = last_ = std::chrono::steady_clock::now();
}

Progress::~Progress() { Done(); }

void Progress::Update(long done, long total, const std::string& detail) {
  if (!enabled_ || total <= 0) return;
  const auto now = std::chrono::steady_clock::now();
  // Redraw at most ten times a second, and only once the job has run long enough to matter.
  if (done < total && (now - last_ < std::chrono::milliseconds(100) || now - start_ < std::chrono::milliseconds(700)))
    return;
  last_ = now;
  const double fraction = static_cast<double>(done) / static_cast<double>(total);
  const int width = 30;
  const int filled = static_cast<int>(fraction * width + 0.5);
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double eta = fraction > 0 ? elapsed * (1.0 - fraction) / fraction : 0.0;
  std::fprintf(stderr, "\r%s [%.*s%*s] %3d%%  %ld/%ld%s%s  eta %.0fs ", label_.c_str(), filled,
               "##############################", width - filled, "", static_cast<int>(fraction * 100 + 0.5), done,
               total, detail.empty() ? "" : "  ", detail.c_str(), eta);
  std::fflush(stderr);
  drawn_ = true;
}

void Progress::Done() {
  if (drawn_) std::fputs("\n", stderr);
  drawn_ = false;
}

FirstUseProgress::FirstUseProgress(std::string what, bool quiet)
    : what_(std::move(what)), quiet_(quiet), bar_(what_, quiet), start_(Clock::now()) {
  corpus_ready_at_ = start_;
}

void FirstUseProgress::operator()(const std::string& stage, int done, int total) {
  const std::lock_guard<std::mutex> guard(lock_);
  if (stage == synth::kWaitingStage) {
    if (quiet_) return;
    bar_.Done();
    std::fprintf(stderr, "viaface: waiting for another viaface process to make the default %s\n",
                 corpus_ready_ ? what_.c_str() : "corpus");
    return;
  }
  if (stage == "corpus" && done >= total && !corpus_ready_) {
    corpus_ready_ = true;
    corpus_ready_at_ = Clock::now();
  }
  if (stage != shown_ && !quiet_ && ::isatty(STDERR_FILENO)) {
    bar_.Done();
    std::fprintf(stderr, "viaface: default %s: %s\n", what_.c_str(), stage.c_str());
    shown_ = stage;
  }
  bar_.Update(done, total);
}

void FirstUseProgress::Report(bool corpus_made, bool made) {
  const std::lock_guard<std::mutex> guard(lock_);
  bar_.Done();
  if (quiet_) return;
  const auto seconds = [](Clock::time_point from, Clock::time_point to) {
    return std::chrono::duration<double>(to - from).count();
  };
  if (corpus_made)
    std::fprintf(stderr, "viaface: made the default corpus (first use, %.0f s)\n", seconds(start_, corpus_ready_at_));
  if (made)
    std::fprintf(stderr, "viaface: made the default %s (first use, %.0f s)\n", what_.c_str(),
                 seconds(corpus_ready_at_, Clock::now()));
}

}  // namespace viaface::tools
