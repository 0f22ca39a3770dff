#include "viaface/corpus/marker_track.h"

#include <cassert>
#include <cmath>

#include "viaface/base/error.h"

namespace viaface::corpus {

std::string_view ToString(MarkerRole role) {
  switch (role) {
    case MarkerRole::kFace: return "face";
    case MarkerRole::kHead: return "head";
  }
  return "face";
}

MarkerRole MarkerRoleFromString(std::string_view text) {
  if (text == "face") return MarkerRole::kFace;
  if (text == "head") return MarkerRole::kHead;
  throw InputError("marker role '" + std::string(text) + "' is neither 'face' nor 'head'");
}

int MarkerTrack::IndexOf(std::string_view name) const {
  for (int i = 0; i < marker_count(); ++i) {
    if (markers[i].name == name) return i;
  }
  return -1;
}

std::vector<int> MarkerTrack::IndicesWithRole(MarkerRole role) const {
  std::vector<int> indices;
  for (int i = 0; i < marker_count(); ++i) {
    if (markers[i].role == role) indices.push_back(i);
  }
  return indices;
}

bool MarkerTrack::IsPresent(int frame, int marker) const {
  // A gap is NaN in all three coordinates; a present sample is finite in all three.
  return positions.row(frame).segment<3>(3 * marker).allFinite();
}

MarkerTrack MarkerTrack::Select(const std::vector<int>& marker_indices) const {
  MarkerTrack out;
  out.rate_hz = rate_hz;
  out.start_time_s = start_time_s;
  out.positions.resize(positions.rows(), 3 * static_cast<Eigen::Index>(marker_indices.size()));
  for (size_t j = 0; j < marker_indices.size(); ++j) {
    const int i = marker_indices[j];
    assert(i >= 0 && i < marker_count() && "Select: marker index out of range");
    out.markers.push_back(markers[i]);
    out.positions.middleCols(3 * static_cast<Eigen::Index>(j), 3) = positions.middleCols(3 * i, 3);
  }
  return out;
}

}  // namespace viaface::corpus
