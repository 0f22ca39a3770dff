// Codex channels to face markers (say_markers.h).
#include "say_markers.h"

#include <limits>

namespace viaface::synth::detail {

Eigen::MatrixXd CodexMarkersOfChannels(const codex::CodexChannels& ch, const Eigen::MatrixXd& channels) {
  if (ch.output_map.size() == 0) return channels;
  Eigen::MatrixXd markers = channels * ch.output_map.transpose();
  if (ch.output_offset.size() > 0) markers.rowwise() += ch.output_offset.transpose();
  return markers;
}

Eigen::MatrixXd ApplyRetarget(const MarkerRetarget& retarget, const Eigen::MatrixXd& codex_markers) {
  const int frames = static_cast<int>(codex_markers.rows());
  Eigen::MatrixXd out(frames, 3 * static_cast<Eigen::Index>(retarget.source.size()));
  for (std::size_t j = 0; j < retarget.source.size(); ++j) {
    const auto col = static_cast<Eigen::Index>(3 * j);
    if (retarget.source[j] < 0) {
      out.middleCols(col, 3).setConstant(std::numeric_limits<double>::quiet_NaN());
      continue;
    }
    out.middleCols(col, 3) = codex_markers.middleCols(3 * retarget.source[j], 3);
    out.middleCols(col, 3).rowwise() += retarget.offset.segment<3>(col).transpose();
  }
  return out;
}

corpus::MarkerTrack CodexMarkerTrack(const codex::Codex& codex, double rate_hz, const Eigen::MatrixXd& markers) {
  corpus::MarkerTrack track;
  track.rate_hz = rate_hz;
  for (const auto& name : codex.channels().marker_names) track.markers.push_back({name, corpus::MarkerRole::kFace});
  track.positions = markers;
  return track;
}

}  // namespace viaface::synth::detail
