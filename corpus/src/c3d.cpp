#include "viaface/corpus/c3d.h"

#include <algorithm>
#include <bit>
#include <cassert>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <utility>

#include "viaface/base/atomic_output_file.h"
#include "viaface/base/error.h"

namespace viaface::corpus {
namespace {

constexpr int kBlockBytes = 512;
constexpr std::uint8_t kSignature = 0x50;  // second byte of every C3D file
constexpr std::uint8_t kIntel = 84, kDec = 85, kMips = 86;
constexpr int kMaxLabelsPerParameter = 255;  // a dimension is one byte

std::string Upper(std::string_view text) {
  std::string out(text);
  std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  return out;
}

std::string TrimRight(std::string_view text) {
  while (!text.empty() && (text.back() == ' ' || text.back() == '\0')) text.remove_suffix(1);
  while (!text.empty() && text.front() == ' ') text.remove_prefix(1);
  return std::string(text);
}

std::string Byte(std::size_t offset) { return "byte " + std::to_string(offset); }

// Bounds-checked little-endian access to the file's bytes (Intel processor type).
class ByteReader {
 public:
  ByteReader(std::span<const std::uint8_t> bytes, std::string name) : bytes_(bytes), name_(std::move(name)) {}

  [[noreturn]] void Fail(std::size_t offset, const std::string& cause) const { throw InputError(name_, Byte(offset), cause); }

  void Need(std::size_t offset, std::size_t count, const char* what) const {
    if (offset > bytes_.size() || count > bytes_.size() - offset) {
      Fail(std::min(offset, bytes_.size()), std::string("file ends inside ") + what + " (needs bytes " + std::to_string(offset) +
                                                 ".." + std::to_string(offset + count) + ", file has " +
                                                 std::to_string(bytes_.size()) + ")");
    }
  }
  std::uint8_t U8(std::size_t offset, const char* what) const {
    Need(offset, 1, what);
    return bytes_[offset];
  }
  std::int8_t I8(std::size_t offset, const char* what) const { return static_cast<std::int8_t>(U8(offset, what)); }
  std::uint16_t U16(std::size_t offset, const char* what) const {
    Need(offset, 2, what);
    return static_cast<std::uint16_t>(bytes_[offset] | (bytes_[offset + 1] << 8));
  }
  std::int16_t I16(std::size_t offset, const char* what) const { return static_cast<std::int16_t>(U16(offset, what)); }
  float F32(std::size_t offset, const char* what) const {
    Need(offset, 4, what);
    return UncheckedF32(offset);
  }
  float UncheckedF32(std::size_t offset) const {
    const std::uint32_t bits = static_cast<std::uint32_t>(bytes_[offset]) | (static_cast<std::uint32_t>(bytes_[offset + 1]) << 8) |
                               (static_cast<std::uint32_t>(bytes_[offset + 2]) << 16) |
                               (static_cast<std::uint32_t>(bytes_[offset + 3]) << 24);
    return std::bit_cast<float>(bits);
  }
  std::int16_t UncheckedI16(std::size_t offset) const {
    return static_cast<std::int16_t>(bytes_[offset] | (bytes_[offset + 1] << 8));
  }
  std::string_view Chars(std::size_t offset, std::size_t count, const char* what) const {
    Need(offset, count, what);
    return {reinterpret_cast<const char*>(bytes_.data() + offset), count};
  }
  std::size_t size() const { return bytes_.size(); }
  const std::string& name() const { return name_; }

 private:
  std::span<const std::uint8_t> bytes_;
  std::string name_;
};

struct Parameter {
  std::size_t entry_offset = 0;  // where the parameter's record starts, for error messages
  int type = 0;                  // -1 char, 1 byte, 2 int16, 4 float
  std::vector<int> dims;
  std::size_t data_offset = 0;
  std::size_t element_count() const {
    std::size_t count = 1;
    for (int d : dims) count *= static_cast<std::size_t>(d);
    return count;
  }
};

// Parameters keyed "GROUP:NAME" (upper case).
using ParameterMap = std::map<std::string, Parameter>;

ParameterMap ReadParameters(const ByteReader& in, std::size_t section_start, std::size_t section_end) {
  std::map<int, std::string> group_names;
  std::vector<std::pair<int, std::pair<std::string, Parameter>>> pending;  // group id, (name, parameter)
  std::size_t p = section_start + 4;
  while (p + 2 <= section_end) {
    const int name_length = std::abs(in.I8(p, "a parameter record"));
    const int group_id = in.I8(p + 1, "a parameter record");
    if (name_length == 0 || group_id == 0) break;  // no more records
    const std::string name = Upper(in.Chars(p + 2, name_length, "a parameter name"));
    const std::size_t offset_at = p + 2 + name_length;
    const int next_offset = in.U16(offset_at, "a parameter record");
    if (group_id > 0) {
      Parameter parameter;
      parameter.entry_offset = p;
      parameter.type = in.I8(offset_at + 2, "a parameter type");
      if (parameter.type != -1 && parameter.type != 1 && parameter.type != 2 && parameter.type != 4) {
        in.Fail(offset_at + 2, "parameter '" + name + "' has unknown data type " + std::to_string(parameter.type) +
                                   " (expected -1, 1, 2 or 4)");
      }
      const int dim_count = in.U8(offset_at + 3, "a parameter's dimension count");
      for (int d = 0; d < dim_count; ++d) parameter.dims.push_back(in.U8(offset_at + 4 + d, "a parameter's dimensions"));
      parameter.data_offset = offset_at + 4 + dim_count;
      in.Need(parameter.data_offset, parameter.element_count() * std::abs(parameter.type), "a parameter's data");
      pending.push_back({group_id, {name, parameter}});
    } else {
      group_names[-group_id] = name;
    }
    if (next_offset == 0) break;  // the last record
    p = offset_at + next_offset;
  }
  ParameterMap parameters;
  for (auto& [group_id, entry] : pending) {
    const auto group = group_names.find(group_id);
    if (group == group_names.end()) continue;  // a parameter of a group that was never declared: ignored
    parameters.emplace(group->second + ":" + entry.first, entry.second);
  }
  return parameters;
}

double NumberAt(const ByteReader& in, const Parameter& parameter, std::size_t index) {
  switch (parameter.type) {
    case 1: return in.U8(parameter.data_offset + index, "a parameter's data");
    // int16 parameters such as USED, FRAMES and DATA_START are read unsigned by convention (> 32767).
    case 2: return in.U16(parameter.data_offset + 2 * index, "a parameter's data");
    case 4: return in.F32(parameter.data_offset + 4 * index, "a parameter's data");
    default: in.Fail(parameter.entry_offset, "expected a number, found a character parameter");
  }
}

std::optional<double> FindNumber(const ByteReader& in, const ParameterMap& parameters, const std::string& key) {
  const auto it = parameters.find(key);
  if (it == parameters.end() || it->second.element_count() == 0 || it->second.type == -1) return std::nullopt;
  return NumberAt(in, it->second, 0);
}

// A character parameter as strings: 2-D (width × count) gives count strings, 1-D gives one.
std::vector<std::string> FindStrings(const ByteReader& in, const ParameterMap& parameters, const std::string& key) {
  const auto it = parameters.find(key);
  if (it == parameters.end() || it->second.type != -1) return {};
  const Parameter& parameter = it->second;
  if (parameter.dims.empty()) return {};
  const std::size_t width = parameter.dims[0];
  std::size_t count = 1;
  for (std::size_t d = 1; d < parameter.dims.size(); ++d) count *= parameter.dims[d];
  std::vector<std::string> strings;
  for (std::size_t i = 0; i < count; ++i) {
    strings.push_back(TrimRight(in.Chars(parameter.data_offset + i * width, width, "a parameter's data")));
  }
  return strings;
}

// LABELS, then LABELS2, LABELS3, … (C3D's way of holding more than 255 labels).
std::vector<std::string> FindStringSeries(const ByteReader& in, const ParameterMap& parameters, const std::string& key) {
  std::vector<std::string> all = FindStrings(in, parameters, key);
  for (int n = 2;; ++n) {
    const std::string next = key + std::to_string(n);
    if (parameters.find(next) == parameters.end()) break;
    const auto more = FindStrings(in, parameters, next);
    all.insert(all.end(), more.begin(), more.end());
  }
  return all;
}

double UnitToMm(const std::string& units, const ByteReader& in, std::size_t offset) {
  const std::string u = Upper(units);
  if (u.empty() || u == "MM") return 1.0;
  if (u == "CM") return 10.0;
  if (u == "M") return 1000.0;
  in.Fail(offset, "POINT:UNITS '" + units + "' is not mm, cm or m");
}

}  // namespace

C3dPoints ReadC3dPointsFromMemory(std::span<const std::uint8_t> bytes, const std::string& name, const C3dReadOptions& options) {
  const ByteReader in(bytes, name);
  in.Need(0, kBlockBytes, "the 512-byte header block");
  const int parameter_block = in.U8(0, "the header");
  if (in.U8(1, "the header") != kSignature) {
    in.Fail(1, "not a C3D file (byte 1 is " + std::to_string(in.U8(1, "the header")) + ", a C3D file has 80 = 0x50)");
  }
  if (parameter_block < 2) in.Fail(0, "parameter section block number is " + std::to_string(parameter_block) + " (must be ≥ 2)");
  const std::size_t section_start = static_cast<std::size_t>(parameter_block - 1) * kBlockBytes;
  in.Need(section_start, 4, "the parameter section's first block");
  const int processor = in.U8(section_start + 3, "the parameter section");
  if (processor != kIntel) {
    const std::string kind = processor == kDec ? "DEC (VAX)" : processor == kMips ? "MIPS (SGI)" : "an unknown";
    in.Fail(section_start + 3, "processor type " + std::to_string(processor) + " is " + kind +
                                   "; only Intel (84) C3D files are supported — convert the file with its vendor tool");
  }
  const int block_count = in.U8(section_start + 2, "the parameter section");
  const std::size_t section_end = std::min(in.size(), section_start + static_cast<std::size_t>(std::max(block_count, 1)) * kBlockBytes);
  const ParameterMap parameters = ReadParameters(in, section_start, section_end);

  // Parameters win over the header where both exist (the header's 16-bit fields overflow).
  const int header_points = in.U16(2, "the header");
  const int header_analog = in.U16(4, "the header");
  const int first_frame = in.U16(6, "the header");
  const int last_frame = in.U16(8, "the header");
  const double header_scale = in.F32(12, "the header");
  const int header_data_start = in.U16(16, "the header");
  const double header_rate = in.F32(20, "the header");

  const auto used = FindNumber(in, parameters, "POINT:USED");
  const int points = used ? static_cast<int>(*used) : header_points;
  const double scale = FindNumber(in, parameters, "POINT:SCALE").value_or(header_scale);
  const double rate_hz = FindNumber(in, parameters, "POINT:RATE").value_or(header_rate);
  const int data_start = static_cast<int>(FindNumber(in, parameters, "POINT:DATA_START").value_or(header_data_start));
  int frames = last_frame >= first_frame ? last_frame - first_frame + 1 : 0;
  if (const auto declared = FindNumber(in, parameters, "POINT:FRAMES"); declared && *declared > frames && *declared <= 1e9) {
    frames = static_cast<int>(*declared);
  }
  if (!std::isfinite(scale) || scale == 0.0) in.Fail(12, "POINT:SCALE is " + std::to_string(scale) + " (must be non-zero)");
  if (!std::isfinite(rate_hz) || rate_hz <= 0.0) in.Fail(20, "frame rate is " + std::to_string(rate_hz) + " Hz (must be positive)");
  if (data_start < 2) in.Fail(16, "data section block number is " + std::to_string(data_start) + " (must be ≥ 2)");
  if (points <= 0) in.Fail(2, "no points (POINT:USED is 0)");
  if (frames <= 0) in.Fail(6, "no frames (first frame " + std::to_string(first_frame) + ", last " + std::to_string(last_frame) + ")");

  C3dPoints out;
  out.scale = scale;
  const auto units_list = FindStrings(in, parameters, "POINT:UNITS");
  out.units = units_list.empty() || units_list[0].empty() ? "mm" : units_list[0];
  const double to_mm = UnitToMm(out.units, in, parameters.count("POINT:UNITS") ? parameters.at("POINT:UNITS").entry_offset : 0);

  const auto labels = FindStringSeries(in, parameters, "POINT:LABELS");
  const auto descriptions = FindStringSeries(in, parameters, "POINT:DESCRIPTIONS");
  MarkerTrack& track = out.track;
  track.rate_hz = rate_hz;
  track.start_time_s = (std::max(first_frame, 1) - 1) / rate_hz;
  for (int m = 0; m < points; ++m) {
    MarkerInfo info;
    info.name = m < static_cast<int>(labels.size()) && !labels[m].empty() ? labels[m] : "POINT" + std::to_string(m + 1);
    if (m < static_cast<int>(descriptions.size()) && Upper(descriptions[m]) == "HEAD") info.role = MarkerRole::kHead;
    track.markers.push_back(std::move(info));
  }
  for (const auto& head : options.head_markers) {
    const int index = track.IndexOf(head);
    if (index < 0) throw InputError(name, "", "head marker '" + head + "' is not a point label of this file");
    track.markers[index].role = MarkerRole::kHead;
  }

  // Frame data: per frame, points × (x, y, z, residual word), then the analog samples.
  const bool is_float = scale < 0;
  const std::size_t word_bytes = is_float ? 4 : 2;
  const std::size_t frame_bytes = (4 * static_cast<std::size_t>(points) + header_analog) * word_bytes;
  const std::size_t data_offset = static_cast<std::size_t>(data_start - 1) * kBlockBytes;
  if (data_offset > in.size()) in.Fail(16, "data section starts at byte " + std::to_string(data_offset) + ", past the end of the file");
  const std::size_t available_frames = frame_bytes == 0 ? frames : (in.size() - data_offset) / frame_bytes;
  if (available_frames < static_cast<std::size_t>(frames)) {
    const std::size_t end = data_offset + available_frames * frame_bytes;
    in.Fail(std::min(in.size(), end), "file ends inside frame " + std::to_string(first_frame + available_frames) + " of " +
                                          std::to_string(frames) + " (each frame needs " + std::to_string(frame_bytes) +
                                          " bytes from byte " + std::to_string(data_offset) + ")");
  }
  const double coordinate_scale = (is_float ? 1.0 : scale) * to_mm;
  const double residual_unit = std::abs(scale) * to_mm;
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  track.positions.resize(frames, 3 * static_cast<Eigen::Index>(points));
  out.residual_mm.resize(frames, points);
  out.camera_mask.resize(frames, points);
  for (int f = 0; f < frames; ++f) {
    std::size_t at = data_offset + static_cast<std::size_t>(f) * frame_bytes;
    for (int m = 0; m < points; ++m, at += 4 * word_bytes) {
      double xyz[3];
      int residual_word;
      if (is_float) {
        for (int k = 0; k < 3; ++k) xyz[k] = in.UncheckedF32(at + 4 * k);
        const float r = in.UncheckedF32(at + 12);
        // The fourth float holds the 16-bit residual word as a number.
        residual_word = std::isfinite(r) && r >= -32768.0f && r <= 32767.0f ? static_cast<int>(r) : -1;
      } else {
        for (int k = 0; k < 3; ++k) xyz[k] = in.UncheckedI16(at + 2 * k);
        residual_word = in.UncheckedI16(at + 6);
      }
      for (double& v : xyz) v *= coordinate_scale;
      // Non-finite coordinates (some writers mark gaps with NaN; a huge scale can overflow) are gaps too.
      const bool present = residual_word >= 0 && std::isfinite(xyz[0]) && std::isfinite(xyz[1]) && std::isfinite(xyz[2]);
      for (int k = 0; k < 3; ++k) track.positions(f, 3 * m + k) = present ? xyz[k] : kNaN;
      out.residual_mm(f, m) = present ? static_cast<float>((residual_word & 0xff) * residual_unit) : -1.0f;
      out.camera_mask(f, m) = present ? static_cast<std::uint8_t>((residual_word >> 8) & 0x7f) : 0;
    }
  }
  return out;
}

C3dPoints ReadC3dPoints(const std::filesystem::path& path, const C3dReadOptions& options) {
  const std::string name = path.string();
  std::error_code error;
  if (!std::filesystem::exists(path, error)) throw InputError(name, "", "no such file");
  if (std::filesystem::is_directory(path, error)) throw InputError(name, "", "is a folder, not a C3D file");
  std::ifstream stream(path, std::ios::binary);
  if (!stream) throw InputError(name, "", "cannot open for reading");
  // One read of the whole file: C3D offsets are absolute, and a sized buffer avoids regrowth.
  const auto size = std::filesystem::file_size(path, error);
  if (error) throw InputError(name, "", "cannot get the file size: " + error.message());
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
  if (!stream.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()))) {
    throw InputError(name, "byte " + std::to_string(stream.gcount()), "read error");
  }
  return ReadC3dPointsFromMemory(bytes, name, options);
}

MarkerTrack ReadC3d(const std::filesystem::path& path, const C3dReadOptions& options) {
  return ReadC3dPoints(path, options).track;
}

namespace {

// Little-endian byte sink for the writer.
class ByteWriter {
 public:
  void U8(int value) { bytes_.push_back(static_cast<std::uint8_t>(value)); }
  void I16(int value) {
    const auto v = static_cast<std::uint16_t>(value);
    bytes_.push_back(static_cast<std::uint8_t>(v & 0xff));
    bytes_.push_back(static_cast<std::uint8_t>(v >> 8));
  }
  void F32(float value) {
    const auto bits = std::bit_cast<std::uint32_t>(value);
    for (int k = 0; k < 4; ++k) bytes_.push_back(static_cast<std::uint8_t>(bits >> (8 * k)));
  }
  void Chars(std::string_view text, std::size_t width) {
    for (std::size_t i = 0; i < width; ++i) bytes_.push_back(static_cast<std::uint8_t>(i < text.size() ? text[i] : ' '));
  }
  void PadToBlock() { bytes_.resize((bytes_.size() + kBlockBytes - 1) / kBlockBytes * kBlockBytes, 0); }
  void PutI16At(std::size_t offset, int value) {
    const auto v = static_cast<std::uint16_t>(value);
    bytes_[offset] = static_cast<std::uint8_t>(v & 0xff);
    bytes_[offset + 1] = static_cast<std::uint8_t>(v >> 8);
  }
  std::size_t size() const { return bytes_.size(); }
  std::vector<std::uint8_t>& bytes() { return bytes_; }

 private:
  std::vector<std::uint8_t> bytes_;
};

// One parameter record: name, group id, offset to next, type, dims, data, empty description.
struct ParameterWriter {
  ByteWriter& out;
  int group_id;
  std::size_t last_offset_field = 0;

  void Begin(std::string_view name, int type, const std::vector<int>& dims) {
    out.U8(static_cast<int>(name.size()));
    out.U8(group_id);
    out.Chars(name, name.size());
    last_offset_field = out.size();
    out.I16(0);  // patched in End()
    out.U8(type);
    out.U8(static_cast<int>(dims.size()));
    for (int d : dims) out.U8(d);
  }
  void End() {
    out.U8(0);  // description length
    out.PutI16At(last_offset_field, static_cast<int>(out.size() - last_offset_field));
  }
  void Int16(std::string_view name, int value) {
    Begin(name, 2, {});
    out.I16(value);
    End();
  }
  void Float(std::string_view name, float value) {
    Begin(name, 4, {});
    out.F32(value);
    End();
  }
  void String(std::string_view name, std::string_view value) {
    Begin(name, -1, {static_cast<int>(value.size())});
    out.Chars(value, value.size());
    End();
  }
  void Strings(std::string_view name, const std::vector<std::string>& values, std::size_t width) {
    Begin(name, -1, {static_cast<int>(width), static_cast<int>(values.size())});
    for (const auto& v : values) out.Chars(v, width);
    End();
  }
};

void Group(ByteWriter& out, std::string_view name, int id) {
  out.U8(static_cast<int>(name.size()));
  out.U8(-id);
  out.Chars(name, name.size());
  out.I16(3);  // offset to next: this field (2) + description length byte (1)
  out.U8(0);
}


// residual_mm and camera_mask: F × M or empty (then 0 for every present sample).
std::vector<std::uint8_t> Encode(const MarkerTrack& track, const Eigen::MatrixXf& residual_mm,
                                 const Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic>& camera_mask,
                                 const C3dWriteOptions& options, const std::string& name) {
  assert((residual_mm.size() == 0 || (residual_mm.rows() == track.frame_count() && residual_mm.cols() == track.marker_count())) &&
         "EncodeC3d: residuals must be F × M");
  assert((camera_mask.size() == 0 || (camera_mask.rows() == track.frame_count() && camera_mask.cols() == track.marker_count())) &&
         "EncodeC3d: camera masks must be F × M");
  assert(track.positions.cols() == 3 * track.marker_count() && "EncodeC3d: positions do not match markers");
  assert(track.rate_hz > 0 && "EncodeC3d: rate must be positive");
  assert(options.scale != 0.0 && std::isfinite(options.scale) && "EncodeC3d: scale must be non-zero");
  const int points = track.marker_count();
  const int frames = track.frame_count();
  if (points > kMaxLabelsPerParameter) {
    throw InputError(name, "", std::to_string(points) + " markers; this writer holds at most 255 (one LABELS parameter)");
  }
  if (frames < 1) throw InputError(name, "", "no frames to write");
  std::set<std::string> seen;
  std::size_t label_width = 4;
  for (const auto& marker : track.markers) {
    if (marker.name.empty() || marker.name.size() > 32 || !seen.insert(marker.name).second) {
      throw InputError(name, "", "marker name '" + marker.name + "' cannot be a C3D label (empty, longer than 32, or duplicate)");
    }
    label_width = std::max(label_width, marker.name.size());
  }
  const double start_frame = std::round(track.start_time_s * track.rate_hz);
  if (!(start_frame >= 0) || start_frame + frames > 65535) {
    throw InputError(name, "", "frames " + std::to_string(start_frame + 1) + ".." + std::to_string(start_frame + frames) +
                                   " do not fit C3D's 16-bit frame numbers (1..65535)");
  }
  const int first_frame = static_cast<int>(start_frame) + 1;
  const int last_frame = first_frame + frames - 1;
  const bool is_float = options.scale < 0;

  // Parameter section first (its size fixes the data start), then the header in front of it.
  ByteWriter params;
  params.U8(1);  // first parameter record is in this block
  params.U8(kSignature);
  params.U8(0);  // block count, patched below
  params.U8(kIntel);
  Group(params, "POINT", 1);
  ParameterWriter point{params, 1};
  point.Int16("USED", points);
  point.Float("SCALE", static_cast<float>(options.scale));
  point.Float("RATE", static_cast<float>(track.rate_hz));
  const std::size_t data_start_field = params.size() + 2 + 10 + 2 + 2;  // name len, id, "DATA_START", offset, type, dims
  point.Int16("DATA_START", 0);                                       // patched below
  point.Int16("FRAMES", frames);
  point.String("UNITS", "mm");
  std::vector<std::string> labels, descriptions;
  for (const auto& marker : track.markers) {
    labels.push_back(marker.name);
    descriptions.push_back(std::string(ToString(marker.role)));
  }
  point.Strings("LABELS", labels, label_width);
  point.Strings("DESCRIPTIONS", descriptions, 4);
  Group(params, "ANALOG", 2);
  ParameterWriter analog{params, 2};
  analog.Int16("USED", 0);
  analog.Float("RATE", static_cast<float>(track.rate_hz));
  // The last record's offset-to-next is 0: rewrite it.
  params.PutI16At(analog.last_offset_field, 0);
  params.PadToBlock();
  const int parameter_blocks = static_cast<int>(params.size() / kBlockBytes);
  params.bytes()[2] = static_cast<std::uint8_t>(parameter_blocks);
  const int data_start = 2 + parameter_blocks;
  params.PutI16At(data_start_field, data_start);

  ByteWriter out;
  out.U8(2);  // parameter section starts in block 2
  out.U8(kSignature);
  out.I16(points);
  out.I16(0);  // analog samples per frame
  out.I16(first_frame);
  out.I16(last_frame);
  out.I16(0);  // maximum interpolation gap
  out.F32(static_cast<float>(options.scale));
  out.I16(data_start);
  out.I16(0);  // analog samples per frame per channel
  out.F32(static_cast<float>(track.rate_hz));
  out.PadToBlock();
  auto& bytes = out.bytes();
  bytes.insert(bytes.end(), params.bytes().begin(), params.bytes().end());

  const std::size_t frame_bytes = 4 * static_cast<std::size_t>(points) * (is_float ? 4 : 2);
  bytes.reserve(bytes.size() + frame_bytes * frames + kBlockBytes);
  for (int f = 0; f < frames; ++f) {
    for (int m = 0; m < points; ++m) {
      const bool present = track.IsPresent(f, m) && (residual_mm.size() == 0 || residual_mm(f, m) >= 0);
      // Residual word: camera mask in the high byte, residual in units of |scale| in the low byte.
      int residual_word = -1;
      if (present) {
        const double counts = residual_mm.size() == 0 ? 0.0 : std::round(residual_mm(f, m) / std::abs(options.scale));
        const int mask = camera_mask.size() == 0 ? 0 : camera_mask(f, m) & 0x7f;
        residual_word = (mask << 8) | static_cast<int>(std::clamp(counts, 0.0, 255.0));
      }
      if (is_float) {
        for (int k = 0; k < 3; ++k) out.F32(present ? static_cast<float>(track.positions(f, 3 * m + k)) : 0.0f);
        out.F32(static_cast<float>(residual_word));
        continue;
      }
      for (int k = 0; k < 3; ++k) {
        const double counts = present ? std::round(track.positions(f, 3 * m + k) / options.scale) : 0.0;
        if (counts < -32768 || counts > 32767) {
          throw InputError(name, "frame " + std::to_string(f), "marker '" + track.markers[m].name + "' at " +
                                                                     std::to_string(track.positions(f, 3 * m + k)) +
                                                                     " mm does not fit 16-bit integers at scale " +
                                                                     std::to_string(options.scale) + " mm (use a larger scale or float storage)");
        }
        out.I16(static_cast<int>(counts));
      }
      out.I16(residual_word);
    }
  }
  out.PadToBlock();
  return std::move(out.bytes());
}

void WriteBytes(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes) {
  base::AtomicOutputFile output(path);
  std::FILE* file = std::fopen(output.temp_path().c_str(), "wb");
  if (file == nullptr) throw InputError(path.string(), "", "cannot create temporary file '" + output.temp_path().string() + "'");
  bool ok = std::fwrite(bytes.data(), 1, bytes.size(), file) == bytes.size();
  ok = (std::fclose(file) == 0) && ok;
  if (!ok) throw InputError(path.string(), "", "write failed (disk full?)");
  output.Commit();
}

}  // namespace

std::vector<std::uint8_t> EncodeC3d(const MarkerTrack& track, const C3dWriteOptions& options, const std::string& name) {
  return Encode(track, {}, {}, options, name);
}

std::vector<std::uint8_t> EncodeC3dPoints(const C3dPoints& points, const C3dWriteOptions& options, const std::string& name) {
  return Encode(points.track, points.residual_mm, points.camera_mask, options, name);
}

void WriteC3d(const std::filesystem::path& path, const MarkerTrack& track, const C3dWriteOptions& options) {
  WriteBytes(path, EncodeC3d(track, options, path.string()));
}

void WriteC3dPoints(const std::filesystem::path& path, const C3dPoints& points, const C3dWriteOptions& options) {
  WriteBytes(path, EncodeC3dPoints(points, options, path.string()));
}

}  // namespace viaface::corpus
