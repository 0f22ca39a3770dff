#include "viaface/synth/arkit_export.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>

#include "viaface/base/error.h"

namespace viaface::synth {

namespace {

constexpr int kLiveLinkValues = 61;  // 52 shapes + head 3 + two eyes 3 each

const char* const kRotationColumns[9] = {"HeadYaw",     "HeadPitch",     "HeadRoll",     "LeftEyeYaw", "LeftEyePitch",
                                         "LeftEyeRoll", "RightEyeYaw",   "RightEyePitch", "RightEyeRoll"};

int NominalRate(double fps) { return std::max(1, static_cast<int>(std::lround(fps))); }

/// The model's rest face markers: the relaxed posture's when it has one, else the mean.
Eigen::VectorXd SourceRest(const face::FaceModel& model) {
  Eigen::VectorXd rest = model.face_marker_mean();
  const auto& postures = model.posture_names();
  const auto relaxed = std::find(postures.begin(), postures.end(), "relaxed");
  if (relaxed != postures.end()) rest += model.marker_basis() * model.posture_coefficients().col(relaxed - postures.begin());
  return rest;
}

/// Appends a number rounded to `step` (0 as "0", no trailing zeros), or null when not finite.
void AppendNumber(std::string& out, double value, int decimals) {
  if (!std::isfinite(value)) {
    out += "null";
    return;
  }
  char buffer[40];
  int n = std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  while (n > 1 && buffer[n - 1] == '0') --n;
  if (n > 0 && buffer[n - 1] == '.') --n;
  std::string_view text(buffer, static_cast<std::size_t>(n));
  if (text == "-0") text = "0";
  out += text;
}

void AppendRows(std::string& out, const char* key, const Eigen::MatrixXd& m, int decimals) {
  out += "\"";
  out += key;
  out += "\":[";
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    out += r ? ",[" : "[";
    for (Eigen::Index c = 0; c < m.cols(); ++c) {
      if (c) out += ",";
      AppendNumber(out, m(r, c), decimals);
    }
    out += "]";
  }
  out += "]";
}

void AppendVector(std::string& out, const char* key, const Eigen::VectorXd& v, int decimals) {
  out += "\"";
  out += key;
  out += "\":[";
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (i) out += ",";
    AppendNumber(out, v(i), decimals);
  }
  out += "]";
}

void AppendNames(std::string& out, const char* key, const std::vector<std::string>& names) {
  out += "\"";
  out += key;
  out += "\":[";
  for (std::size_t i = 0; i < names.size(); ++i) out += (i ? ",\"" : "\"") + names[i] + "\"";
  out += "]";
}

/// Seconds of a Live Link timecode HH:MM:SS:FF.sss at a nominal frame rate; false if malformed.
bool TimecodeSeconds(std::string_view text, int rate, double& seconds) {
  int parts[4] = {0, 0, 0, 0};
  const char* p = text.data();
  const char* end = p + text.size();
  for (int k = 0; k < 4; ++k) {
    auto [q, ec] = std::from_chars(p, end, parts[k]);
    if (ec != std::errc() || q - p != 2 + (k == 3 && rate > 99)) return false;
    p = q;
    if (k < 3) {
      if (p == end || *p != ':') return false;
      ++p;
    }
  }
  int sub = 0;
  if (p != end) {
    if (*p != '.') return false;
    auto [q, ec] = std::from_chars(p + 1, end, sub);
    if (ec != std::errc() || q != end || q - p != 4) return false;
  }
  if (parts[1] > 59 || parts[2] > 59 || parts[3] >= rate) return false;
  seconds = parts[0] * 3600.0 + parts[1] * 60.0 + parts[2] + (parts[3] + sub / 1000.0) / rate;
  return true;
}

}  // namespace

Eigen::Vector3d HeadRotationLiveLink(const Eigen::Matrix3d& r) {
  // R = Ry(a) Rx(b) Rz(c): R(1,2) = −sin b, R(0,2) / R(2,2) = tan a, R(1,0) / R(1,1) = tan c.
  const double b = std::asin(std::clamp(-r(1, 2), -1.0, 1.0));
  const double a = std::atan2(r(0, 2), r(2, 2));
  const double c = std::atan2(r(1, 0), r(1, 1));
  return {-a, b, -c};
}

Eigen::Vector3d EyeRotationLiveLink(const face::RenderExtras& extras) {
  constexpr double kRadPerDeg = M_PI / 180.0;
  return {-extras.gaze_yaw_deg * kRadPerDeg, -extras.gaze_pitch_deg * kRadPerDeg, 0.0};
}

ArkitTrack SolveArkitTrack(const face::ArkitRig& rig, const face::FaceModel& model, const FaceMotion& motion,
                           const face::ArkitSolveOptions& options) {
  const int frames = motion.frames();
  const Eigen::VectorXd rest = SourceRest(model);
  if (rest.size() != 3 * static_cast<Eigen::Index>(motion.marker_names.size()) ||
      motion.face_markers.cols() != rest.size())
    throw InputError("", "face '" + model.name() + "'",
                     "the motion has " + std::to_string(motion.marker_names.size()) + " face markers (" +
                         std::to_string(motion.face_markers.cols()) + " coordinates), the model " +
                         std::to_string(rest.size() / 3));
  face::ArkitSolver solver(rig, motion.marker_names, rest, options);
  ArkitTrack track;
  track.rig = rig.name;
  track.fps = motion.fps;
  track.solved = solver.SolvedShapes();
  track.weights.resize(frames, face::kArkitShapeCount);
  track.head = Eigen::MatrixXd::Zero(frames, 3);
  track.left_eye = track.right_eye = Eigen::MatrixXd::Zero(frames, 3);
  track.fit_rms_mm.resize(frames);
  track.fit_max_mm.resize(frames);
  for (int f = 0; f < frames; ++f) {
    Eigen::VectorXd w = solver.Solve(motion.face_markers.row(f).transpose(), &track.fit_rms_mm(f), &track.fit_max_mm(f));
    const face::RenderExtras extras = f < static_cast<int>(motion.extras.size()) ? motion.extras[f] : face::RenderExtras{};
    face::SetArkitEyeWeights(extras, w);
    track.weights.row(f) = w.transpose();
    if (f < static_cast<int>(motion.head_pose.size()))
      track.head.row(f) = HeadRotationLiveLink(motion.head_pose[f].topLeftCorner<3, 3>().cast<double>()).transpose();
    track.left_eye.row(f) = track.right_eye.row(f) = EyeRotationLiveLink(extras).transpose();
  }
  return track;
}

std::string LiveLinkTimecode(int frame, double fps) {
  const int rate = NominalRate(fps);
  const double position = frame * (rate / fps);  // frames at the nominal rate
  long long whole = static_cast<long long>(std::floor(position + 1e-9));
  long long sub = std::llround((position - whole) * 1000.0);
  if (sub >= 1000) ++whole, sub -= 1000;
  if (sub < 0) sub = 0;
  const long long seconds = whole / rate;
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, rate > 99 ? "%02lld:%02lld:%02lld:%03lld.%03lld" : "%02lld:%02lld:%02lld:%02lld.%03lld",
                seconds / 3600, seconds / 60 % 60, seconds % 60, whole % rate, sub);
  return buffer;
}

std::string LiveLinkCsvHeader() {
  std::string header = "Timecode,BlendShapeCount";
  for (const auto& name : face::ArkitShapeNames()) {
    header += ',';  // two appends, not "," + name: GCC 12's -Wrestrict misfires on that temporary
    header += face::LiveLinkColumnName(name);
  }
  for (const char* column : kRotationColumns) header += std::string(",") + column;
  return header;
}

std::string FormatLiveLinkCsv(const ArkitTrack& track) {
  std::string out = LiveLinkCsvHeader() + "\n";
  out.reserve(out.size() + std::size_t(track.frames()) * 16 * (kLiveLinkValues + 2));
  char buffer[32];
  for (int f = 0; f < track.frames(); ++f) {
    out += LiveLinkTimecode(f, track.fps);
    out += ",61";
    auto value = [&](double v) {
      std::snprintf(buffer, sizeof buffer, ",%.10f", std::isfinite(v) ? v : 0.0);
      out += buffer;
    };
    for (int s = 0; s < face::kArkitShapeCount; ++s) value(track.weights(f, s));
    for (const Eigen::MatrixXd* m : {&track.head, &track.left_eye, &track.right_eye})
      for (int k = 0; k < 3; ++k) value(f < m->rows() ? (*m)(f, k) : 0.0);
    out += "\n";
  }
  return out;
}

LiveLinkCsv ParseLiveLinkCsv(std::string_view text, double fps, const std::string& file) {
  LiveLinkCsv csv;
  csv.track.fps = fps;
  std::vector<std::vector<double>> rows;
  const int rate = NominalRate(fps);
  std::size_t begin = 0;
  long line = 0;
  while (begin < text.size()) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string_view::npos) end = text.size();
    std::string_view row = text.substr(begin, end - begin);
    begin = end + 1;
    ++line;
    if (!row.empty() && row.back() == '\r') row.remove_suffix(1);
    const std::string place = "line " + std::to_string(line);
    if (line == 1) {
      if (row != LiveLinkCsvHeader()) throw InputError(file, place, "not the Live Link Face header");
      continue;
    }
    if (row.empty()) continue;
    std::vector<std::string_view> cells;
    for (std::size_t from = 0;;) {
      const std::size_t comma = row.find(',', from);
      cells.push_back(row.substr(from, comma == std::string_view::npos ? std::string_view::npos : comma - from));
      if (comma == std::string_view::npos) break;
      from = comma + 1;
    }
    if (cells.size() != 2 + kLiveLinkValues)
      throw InputError(file, place, std::to_string(cells.size()) + " columns, expected " + std::to_string(2 + kLiveLinkValues));
    double seconds = 0.0;
    if (!TimecodeSeconds(cells[0], rate, seconds)) throw InputError(file, place, "bad timecode '" + std::string(cells[0]) + "'");
    if (cells[1] != "61") throw InputError(file, place, "BlendShapeCount is not 61");
    std::vector<double> values;
    for (std::size_t c = 2; c < cells.size(); ++c) {
      double v = 0.0;
      const auto [p, ec] = std::from_chars(cells[c].data(), cells[c].data() + cells[c].size(), v);
      if (ec != std::errc() || p != cells[c].data() + cells[c].size())
        throw InputError(file, place + ", column " + std::to_string(c + 1), "not a number");
      values.push_back(v);
    }
    csv.times_s.push_back(seconds);
    rows.push_back(std::move(values));
  }
  const Eigen::Index n = static_cast<Eigen::Index>(rows.size());
  ArkitTrack& t = csv.track;
  t.weights.resize(n, face::kArkitShapeCount);
  t.head.resize(n, 3);
  t.left_eye.resize(n, 3);
  t.right_eye.resize(n, 3);
  for (Eigen::Index f = 0; f < n; ++f) {
    for (int s = 0; s < face::kArkitShapeCount; ++s) t.weights(f, s) = rows[f][s];
    for (int k = 0; k < 3; ++k) {
      t.head(f, k) = rows[f][52 + k];
      t.left_eye(f, k) = rows[f][55 + k];
      t.right_eye(f, k) = rows[f][58 + k];
    }
  }
  return csv;
}

std::string FormatArkitJson(const ArkitTrack& track) {
  std::string out = "{\"format\":\"viaface-arkit\",\"version\":1,\"rig\":\"" + track.rig + "\",\"fps\":";
  AppendNumber(out, track.fps, 6);
  out += ",\"frames\":" + std::to_string(track.frames()) + ",";
  const auto& names = face::ArkitShapeNames();
  AppendNames(out, "names", std::vector<std::string>(names.begin(), names.end()));
  out += ",";
  AppendNames(out, "solved", track.solved);
  out += ",";
  AppendRows(out, "weights", track.weights, 4);
  out += ",";
  AppendRows(out, "head", track.head, 5);
  out += ",";
  AppendRows(out, "left_eye", track.left_eye, 5);
  out += ",";
  AppendRows(out, "right_eye", track.right_eye, 5);
  out += ",";
  AppendVector(out, "fit_rms_mm", track.fit_rms_mm, 4);
  out += ",";
  AppendVector(out, "fit_max_mm", track.fit_max_mm, 4);
  double sum = 0.0, largest = std::numeric_limits<double>::quiet_NaN();
  int counted = 0;
  for (Eigen::Index f = 0; f < track.fit_rms_mm.size(); ++f)
    if (std::isfinite(track.fit_rms_mm(f))) sum += track.fit_rms_mm(f), ++counted;
  for (Eigen::Index f = 0; f < track.fit_max_mm.size(); ++f)
    if (std::isfinite(track.fit_max_mm(f)) && !(track.fit_max_mm(f) <= largest)) largest = track.fit_max_mm(f);
  out += ",\"fit_summary\":{\"rms_mm_mean\":";
  AppendNumber(out, counted ? sum / counted : std::numeric_limits<double>::quiet_NaN(), 4);
  out += ",\"max_mm\":";
  AppendNumber(out, largest, 4);
  out += "}}\n";
  return out;
}

}  // namespace viaface::synth
