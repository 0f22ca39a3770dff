#include "viaface/render/render_benchmark.h"

#include <cassert>
#include <chrono>
#include <ctime>

namespace viaface::render {

RenderBenchResult BenchmarkRender(const MeshTopology& topology, const std::vector<Eigen::Matrix3Xf>& frames_positions,
                                  const RenderOptions& options, int frames) {
  assert(!frames_positions.empty() && frames > 0);
  Renderer renderer(topology, options);
  renderer.FrameCamera(frames_positions.front());
  constexpr int kWarmUpFrames = 5;  // shader compilation (llvmpipe JITs on first draw), first allocations
  for (int i = 0; i < kWarmUpFrames; ++i) renderer.Render(frames_positions[i % frames_positions.size()]);
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  unsigned checksum = 0;  // touch the image so nothing can be skipped
  for (int i = 0; i < frames; ++i) {
    const Image& image = renderer.Render(frames_positions[i % frames_positions.size()]);
    checksum += image.rgb[(i * 7919u) % image.rgb.size()];
  }
  const double cpu_s = double(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  const double elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  (void)checksum;
  return {frames / elapsed_s, frames, 1000 * cpu_s / frames};
}

}  // namespace viaface::render
