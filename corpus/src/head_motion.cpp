#include "viaface/corpus/head_motion.h"

#include <cassert>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <string>

#include "delimited_text.h"
#include "viaface/base/atomic_output_file.h"
#include "viaface/base/error.h"
#include "viaface/corpus/absolute_orientation.h"

namespace viaface::corpus {
namespace {

constexpr const char* kHeadMagic = "viaface-head-motion";

std::string NameList(const MarkerTrack& track, const std::vector<int>& indices) {
  std::string list;
  for (int i : indices) {
    if (!list.empty()) list += ", ";
    list += track.markers[i].name;
  }
  return list.empty() ? std::string("none") : list;
}

// The columns of `points` (3 × H) selected by `columns`.
Eigen::Matrix3Xd Columns(const Eigen::Matrix3Xd& points, const std::vector<int>& columns) {
  Eigen::Matrix3Xd out(3, static_cast<Eigen::Index>(columns.size()));
  for (size_t j = 0; j < columns.size(); ++j) out.col(static_cast<Eigen::Index>(j)) = points.col(columns[j]);
  return out;
}

// 3 × H head-marker positions at frame f (NaN columns for gaps).
Eigen::Matrix3Xd HeadMarkersAt(const MarkerTrack& track, const std::vector<int>& head, int frame) {
  Eigen::Matrix3Xd points(3, static_cast<Eigen::Index>(head.size()));
  for (size_t h = 0; h < head.size(); ++h) points.col(static_cast<Eigen::Index>(h)) = track.Position(frame, head[h]);
  return points;
}

int CountPresent(const Eigen::Matrix3Xd& points) {
  int count = 0;
  for (Eigen::Index h = 0; h < points.cols(); ++h) count += points.col(h).allFinite();
  return count;
}

}  // namespace

HeadMotion EstimateHeadMotion(const MarkerTrack& track, const HeadMotionOptions& options) {
  assert(track.positions.cols() == 3 * track.marker_count() && "EstimateHeadMotion: positions do not match markers");
  const std::vector<int> head = track.IndicesWithRole(MarkerRole::kHead);
  const std::string names = NameList(track, head);
  const int head_count = static_cast<int>(head.size());
  if (head_count < 3) {
    throw InputError("head motion needs at least 3 head markers; the track has " + std::to_string(head_count) + " (" +
                     names + ")");
  }
  const int frames = track.frame_count();
  if (frames == 0) throw InputError("head motion: the track has no frames");

  // Reference frame: given, or the first with all head markers, or the first with the most (≥ 3).
  int reference = options.reference_frame;
  if (reference >= frames || reference < -1) {
    throw InputError("", "frame " + std::to_string(reference),
                     "head-motion reference frame is out of range (the track has " + std::to_string(frames) + " frames)");
  }
  if (reference == -1) {
    int best = -1;
    for (int f = 0; f < frames; ++f) {
      const int present = CountPresent(HeadMarkersAt(track, head, f));
      if (present > best) {
        best = present;
        reference = f;
      }
      if (present == head_count) break;
    }
  }
  const Eigen::Matrix3Xd reference_points = HeadMarkersAt(track, head, reference);
  std::vector<int> reference_present;
  for (int h = 0; h < head_count; ++h) {
    if (reference_points.col(h).allFinite()) reference_present.push_back(h);
  }
  const std::string place = "frame " + std::to_string(reference);
  if (reference_present.size() < 3) {
    throw InputError("", place,
                     "only " + std::to_string(reference_present.size()) + " of the head markers (" + names +
                         ") are present in the reference frame; at least 3 are needed");
  }
  const double spread = RelativeSpread(Columns(reference_points, reference_present));
  if (spread <= kMinRelativeSpread) {
    throw InputError("", place,
                     "the head markers (" + names + ") are collinear or coincide in the reference frame (relative spread " +
                         std::to_string(spread) + "), so they cannot measure head rotation");
  }

  HeadMotion motion;
  motion.rate_hz = track.rate_hz;
  motion.start_time_s = track.start_time_s;
  motion.reference_frame = reference;
  motion.reference_head_markers = reference_points;
  motion.pose.assign(frames, RigidTransform{});
  motion.valid.assign(frames, false);
  for (int f = 0; f < frames; ++f) {
    if (f == reference) {
      motion.valid[f] = true;  // identity by definition
      continue;
    }
    const Eigen::Matrix3Xd points = HeadMarkersAt(track, head, f);
    std::vector<int> common;
    for (int h : reference_present) {
      if (points.col(h).allFinite()) common.push_back(h);
    }
    if (common.size() < 3) continue;
    const Eigen::Matrix3Xd from = Columns(reference_points, common);
    const Eigen::Matrix3Xd to = Columns(points, common);
    // A subset can be collinear even when the full set is not: such a frame is not measured.
    if (RelativeSpread(from) <= kMinRelativeSpread || RelativeSpread(to) <= kMinRelativeSpread) continue;
    motion.pose[f] = AbsoluteOrientation(from, to);
    motion.valid[f] = true;
  }

  // Unmeasured frames: interpolate between the valid neighbours, hold at the ends.
  int previous = -1;
  for (int f = 0; f < frames; ++f) {
    if (motion.valid[f]) {
      previous = f;
      continue;
    }
    int next = f + 1;
    while (next < frames && !motion.valid[next]) ++next;
    if (previous < 0) {
      motion.pose[f] = motion.pose[next];  // the reference frame is valid, so next exists
    } else if (next >= frames) {
      motion.pose[f] = motion.pose[previous];
    } else {
      const double s = static_cast<double>(f - previous) / (next - previous);
      motion.pose[f] = InterpolatePose(motion.pose[previous], motion.pose[next], s);
    }
  }
  return motion;
}

MarkerTrack RemoveHeadMotion(const MarkerTrack& track, const HeadMotion& motion) {
  assert(motion.frame_count() == track.frame_count() && "RemoveHeadMotion: frame counts differ");
  MarkerTrack out = track;
  for (int f = 0; f < track.frame_count(); ++f) {
    const RigidTransform to_reference = motion.pose[f].Inverse();
    for (int m = 0; m < track.marker_count(); ++m) {
      if (track.IsPresent(f, m)) out.SetPosition(f, m, to_reference.Apply(track.Position(f, m)));
    }
  }
  return out;
}

MarkerTrack ApplyHeadMotion(const MarkerTrack& head_fixed_track, const HeadMotion& motion) {
  assert(motion.frame_count() == head_fixed_track.frame_count() && "ApplyHeadMotion: frame counts differ");
  MarkerTrack out = head_fixed_track;
  for (int f = 0; f < out.frame_count(); ++f) {
    for (int m = 0; m < out.marker_count(); ++m) {
      if (out.IsPresent(f, m)) out.SetPosition(f, m, motion.pose[f].Apply(out.Position(f, m)));
    }
  }
  return out;
}

RigidTransform ScaleHeadPose(const RigidTransform& pose, double k) {
  return RigidTransform::FromRotationVector(k * pose.RotationVector(), k * pose.translation);
}

void WriteHeadMotionCsv(const std::filesystem::path& path, const HeadMotion& motion) {
  assert(motion.valid.size() == motion.pose.size() && "WriteHeadMotionCsv: valid and pose differ in length");
  assert(motion.rate_hz > 0 && "WriteHeadMotionCsv: rate must be positive");
  base::AtomicOutputFile output(path);
  {
    std::FILE* file = std::fopen(output.temp_path().c_str(), "wb");
    if (file == nullptr) throw InputError(path.string(), "", "cannot create temporary file '" + output.temp_path().string() + "'");
    bool ok = std::fprintf(file, "# %s 1\n# units: rad mm\n# rate_hz: %.9g\n# reference_frame: %d\ntime_s,rx,ry,rz,tx,ty,tz,valid\n",
                           kHeadMagic, motion.rate_hz, motion.reference_frame) > 0;
    for (int f = 0; f < motion.frame_count() && ok; ++f) {
      const Eigen::Vector3d r = motion.pose[f].RotationVector();
      const Eigen::Vector3d& t = motion.pose[f].translation;
      ok = std::fprintf(file, "%.6f,%.9f,%.9f,%.9f,%.4f,%.4f,%.4f,%d\n", motion.start_time_s + f / motion.rate_hz, r.x(),
                        r.y(), r.z(), t.x(), t.y(), t.z(), motion.valid[f] ? 1 : 0) > 0;
    }
    ok = (std::fclose(file) == 0) && ok;
    if (!ok) throw InputError(path.string(), "", "write failed (disk full?)");
  }
  output.Commit();
}

HeadMotion ReadHeadMotionCsv(const std::filesystem::path& path) {
  using detail::Line;
  const std::string file = path.string();
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) throw InputError(file, "", "no such file");
  std::ifstream stream(path, std::ios::binary);
  if (!stream) throw InputError(file, "", "cannot open for reading");

  static const std::vector<std::string> kColumns = {"time_s", "rx", "ry", "rz", "tx", "ty", "tz", "valid"};
  HeadMotion motion;
  double declared_rate_hz = 0.0;
  int declared_rate_line = 0;
  size_t column_count = 0;
  std::vector<double> times;
  std::vector<int> row_lines;
  int line_number = 0;
  for (std::string line; std::getline(stream, line);) {
    ++line_number;
    const std::string_view text = detail::Trim(line);
    if (text.empty()) continue;
    if (column_count == 0 && text.front() == '#') {
      const auto words = detail::SplitWords(text.substr(1));
      if (words.empty()) continue;
      if (words[0] == kHeadMagic && (words.size() != 2 || words[1] != "1")) {
        throw InputError(file, Line(line_number), "unsupported head-motion format version (this reader knows version 1)");
      }
      if (words[0] == "rate_hz:") {
        if (words.size() != 2 || !detail::ParseFinite(words[1], declared_rate_hz) || declared_rate_hz <= 0) {
          throw InputError(file, Line(line_number), "expected '# rate_hz: R' with a positive rate");
        }
        declared_rate_line = line_number;
      }
      if (words[0] == "reference_frame:") {
        double frame = 0;
        if (words.size() != 2 || !detail::ParseFinite(words[1], frame) || frame < 0 || frame != std::floor(frame)) {
          throw InputError(file, Line(line_number), "expected '# reference_frame: N' with N ≥ 0");
        }
        motion.reference_frame = static_cast<int>(frame);
      }
      continue;
    }
    const auto cells = detail::SplitCells(line, ',');
    if (column_count == 0) {
      const bool with_valid = cells.size() == 8;
      if (cells.size() != 7 && !with_valid) {
        throw InputError(file, Line(line_number), "expected the columns time_s,rx,ry,rz,tx,ty,tz[,valid]");
      }
      for (size_t c = 0; c < cells.size(); ++c) {
        if (cells[c] != kColumns[c]) {
          throw InputError(file, Line(line_number) + ", column " + std::to_string(c + 1),
                           "expected " + detail::Quoted(kColumns[c]) + ", found " + detail::Quoted(cells[c]));
        }
      }
      column_count = cells.size();
      continue;
    }
    if (cells.size() != column_count) {
      throw InputError(file, Line(line_number),
                       "row has " + std::to_string(cells.size()) + " cells, the header has " + std::to_string(column_count));
    }
    double v[8] = {0, 0, 0, 0, 0, 0, 0, 1};
    for (size_t c = 0; c < cells.size(); ++c) {
      if (!detail::ParseFinite(cells[c], v[c]) || (c == 7 && v[c] != 0 && v[c] != 1)) {
        throw InputError(file, Line(line_number) + ", column " + std::to_string(c + 1) + " " + detail::Quoted(kColumns[c]),
                         detail::Quoted(cells[c]) + (c == 7 ? " is not 0 or 1" : " is not a finite number"));
      }
    }
    times.push_back(v[0]);
    row_lines.push_back(line_number);
    motion.pose.push_back(RigidTransform::FromRotationVector({v[1], v[2], v[3]}, {v[4], v[5], v[6]}));
    motion.valid.push_back(v[7] == 1);
  }
  if (column_count == 0) throw InputError(file, "", "no column header (expected time_s,rx,ry,rz,tx,ty,tz)");
  if (times.empty()) throw InputError(file, "", "no frames (the file has a header but no data rows)");
  if (motion.reference_frame >= motion.frame_count()) {
    throw InputError(file, "", "reference frame " + std::to_string(motion.reference_frame) + " is beyond the " +
                                   std::to_string(motion.frame_count()) + " frames");
  }
  motion.rate_hz = detail::UniformRateHz(times, row_lines, file, declared_rate_hz, declared_rate_line);
  motion.start_time_s = times.front();
  motion.reference_head_markers.resize(3, 0);
  return motion;
}

}  // namespace viaface::corpus
