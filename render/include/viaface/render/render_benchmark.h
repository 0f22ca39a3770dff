// Render-only throughput, for the project's benchmark (render + encode is measured elsewhere).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "viaface/render/mesh.h"
#include "viaface/render/renderer.h"

namespace viaface::render {

struct RenderBenchResult {
  double render_fps = 0;        // frames per second over the timed frames (wall clock)
  int frames = 0;               // frames timed
  double cpu_ms_per_frame = 0;  // process CPU time per timed frame, all threads (llvmpipe's too):
                                // steadier than render_fps on a machine shared with other work
};

/// Renders `frames` frames cycling through frames_positions (each 3 × V), after a few
/// untimed warm-up frames, timed with std::chrono::steady_clock and std::clock. Includes normals, upload,
/// draw, MSAA resolve and read-back, i.e. everything Renderer::Render does.
RenderBenchResult BenchmarkRender(const MeshTopology& topology, const std::vector<Eigen::Matrix3Xf>& frames_positions,
                                  const RenderOptions& options, int frames);

}  // namespace viaface::render
