#include "progress.h"

#include <unistd.h>

#include <cstdio>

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

}  // namespace viaface::tools
