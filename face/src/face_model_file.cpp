// The face-model file: a built FaceModel on disk, so loading skips the PCA and the estimator.
//
// Layout (format 1, little-endian):
//   byte 0   magic "VIAFACE\0FACEMODL" (16 bytes)
//   byte 16  u32 format version (1)
//   byte 20  u32 flags (0; no flags are defined in format 1)
//   byte 24  u64 length L of the JSON header
//   byte 32  the JSON header, L bytes of UTF-8: name, units, postures, sizes, markers,
//            estimator, topology (parts, materials, textures) and, for each binary array,
//            {name, dtype, shape, order, offset, bytes} with offset counted from byte 32 + L
//   32 + L   the arrays, back to back: f64 mean, components, component_variance,
//            posture_coefficients, estimator, face_marker_mean, marker_basis; u32 triangles;
//            f32 uvs; u8 texture pixels; derived weights as (u32 row, u32 col, f64 value) triplets
//   end − 4  u32 CRC-32 (IEEE 802.3, as zlib's crc32) of every byte before it
// Matrices are column-major with Eigen's (rows, cols) as the shape; textures are row-major
// (height, width, 3) as render::Image holds them.
#include <nlohmann/json.hpp>

#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "viaface/base/atomic_output_file.h"
#include "viaface/base/checksum.h"
#include "viaface/base/error.h"
#include "viaface/face/face_model.h"

namespace viaface::face {
namespace {

using nlohmann::json;

static_assert(std::endian::native == std::endian::little,
              "the face-model file is little-endian and written with raw copies");

constexpr std::array<char, 16> kMagic = {'V', 'I', 'A', 'F', 'A', 'C', 'E', '\0',
                                         'F', 'A', 'C', 'E', 'M', 'O', 'D', 'L'};
constexpr std::uint32_t kFormatVersion = 1;
constexpr std::size_t kPreambleBytes = 32;  // magic, version, flags, header length
constexpr std::size_t kChecksumBytes = 4;

/// CRC-32 with the reflected IEEE polynomial 0xEDB88320 (the one zlib and PNG use).
std::uint32_t Crc32(const std::uint8_t* data, std::size_t size) { return base::Crc32(std::span<const std::uint8_t>(data, size)); }

template <class T>
void AppendRaw(std::vector<std::uint8_t>& out, const T& value) {
  const auto* p = reinterpret_cast<const std::uint8_t*>(&value);
  out.insert(out.end(), p, p + sizeof(T));
}

template <class T>
T ReadRaw(const std::vector<std::uint8_t>& bytes, std::size_t offset) {
  T value;
  std::memcpy(&value, bytes.data() + offset, sizeof(T));
  return value;
}

template <class T>
constexpr const char* kDtype = nullptr;
template <>
constexpr const char* kDtype<double> = "f64";
template <>
constexpr const char* kDtype<float> = "f32";
template <>
constexpr const char* kDtype<std::uint32_t> = "u32";
template <>
constexpr const char* kDtype<std::uint8_t> = "u8";

/// Collects the binary arrays and their descriptions for the JSON header.
class ArrayWriter {
 public:
  template <class T>
  void Add(const std::string& name, const T* data, std::vector<std::int64_t> shape, const char* order) {
    std::size_t count = 1;
    for (std::int64_t s : shape) count *= static_cast<std::size_t>(s);
    const std::size_t offset = data_.size();
    const auto* p = reinterpret_cast<const std::uint8_t*>(data);
    if (count > 0) data_.insert(data_.end(), p, p + count * sizeof(T));
    arrays_.push_back({{"name", name},
                       {"dtype", kDtype<T>},
                       {"shape", shape},
                       {"order", order},
                       {"offset", offset},
                       {"bytes", count * sizeof(T)}});
  }
  void AddMatrix(const std::string& name, const Eigen::MatrixXd& m) {
    Add(name, m.data(), {m.rows(), m.cols()}, "column-major");
  }
  void AddVector(const std::string& name, const Eigen::VectorXd& v) {
    Add(name, v.data(), {v.size()}, "column-major");
  }
  const std::vector<std::uint8_t>& data() const { return data_; }
  const json& arrays() const { return arrays_; }

 private:
  std::vector<std::uint8_t> data_;
  json arrays_ = json::array();
};

/// Reads fields and arrays of one file, turning every problem into an InputError that names
/// the file and the field or byte offset.
class Reader {
 public:
  Reader(std::string file, const std::vector<std::uint8_t>& bytes, std::size_t data_start, std::size_t data_bytes)
      : file_(std::move(file)), bytes_(bytes), data_start_(data_start), data_bytes_(data_bytes) {}

  [[noreturn]] void Fail(const std::string& place, const std::string& cause) const {
    throw InputError(file_, place, cause);
  }

  const json& Get(const json& object, const std::string& key, const std::string& where) const {
    if (!object.is_object() || !object.contains(key)) Fail("header field '" + where + key + "'", "is missing");
    return object.at(key);
  }
  template <class T>
  T Value(const json& object, const std::string& key, const std::string& where = "") const {
    const json& j = Get(object, key, where);
    try {
      return j.get<T>();
    } catch (const json::exception&) {
      Fail("header field '" + where + key + "'", "has the wrong type (" + std::string(j.type_name()) + ")");
    }
  }

  void IndexArrays(const json& arrays) {
    if (!arrays.is_array()) Fail("header field 'arrays'", "is not a list");
    for (std::size_t i = 0; i < arrays.size(); ++i) {
      const std::string where = "arrays[" + std::to_string(i) + "].";
      const std::string name = Value<std::string>(arrays[i], "name", where);
      if (!index_.emplace(name, arrays[i]).second) Fail("header field 'arrays'", "array '" + name + "' appears twice");
    }
  }

  /// Copies array `name` (of the expected dtype and shape) into `out`.
  template <class T>
  void Read(const std::string& name, const std::vector<std::int64_t>& shape, T* out) const {
    const auto it = index_.find(name);
    if (it == index_.end()) Fail("header field 'arrays'", "array '" + name + "' is missing");
    const json& a = it->second;
    const std::string where = "array '" + name + "'";
    if (Value<std::string>(a, "dtype", name + ".") != kDtype<T>) {
      Fail(where, "has dtype '" + Value<std::string>(a, "dtype", name + ".") + "', expected '" + kDtype<T> + "'");
    }
    const auto stored = Value<std::vector<std::int64_t>>(a, "shape", name + ".");
    if (stored != shape) Fail(where, "has shape " + json(stored).dump() + ", expected " + json(shape).dump());
    std::size_t count = 1;
    for (std::int64_t s : shape) count *= static_cast<std::size_t>(s);
    const auto offset = Value<std::uint64_t>(a, "offset", name + ".");
    const auto size = Value<std::uint64_t>(a, "bytes", name + ".");
    if (size != count * sizeof(T)) Fail(where, "has " + std::to_string(size) + " bytes for its shape");
    if (offset > data_bytes_ || size > data_bytes_ - offset) {
      Fail(where + " at byte offset " + std::to_string(data_start_ + offset),
           "runs past the end of the array section (" + std::to_string(data_bytes_) + " bytes)");
    }
    if (size > 0) std::memcpy(out, bytes_.data() + data_start_ + offset, size);
  }
  /// Refuses, before anything is allocated, an array that could not fit in the file at all.
  void CheckFits(const std::string& name, const std::vector<std::int64_t>& shape, std::size_t element_bytes) const {
    double bytes = static_cast<double>(element_bytes);
    for (std::int64_t s : shape) bytes *= static_cast<double>(s);
    if (bytes > static_cast<double>(data_bytes_)) {
      Fail("array '" + name + "'", "its size in the header exceeds the array section (" + std::to_string(data_bytes_) +
                                       " bytes)");
    }
  }
  Eigen::MatrixXd Matrix(const std::string& name, Eigen::Index rows, Eigen::Index cols) const {
    CheckFits(name, {rows, cols}, sizeof(double));
    Eigen::MatrixXd m(rows, cols);
    Read(name, {rows, cols}, m.data());
    return m;
  }
  Eigen::VectorXd Vector(const std::string& name, Eigen::Index size) const {
    CheckFits(name, {size}, sizeof(double));
    Eigen::VectorXd v(size);
    Read(name, {size}, v.data());
    return v;
  }

 private:
  std::string file_;
  const std::vector<std::uint8_t>& bytes_;
  std::size_t data_start_, data_bytes_;
  std::map<std::string, json> index_;
};

json MaterialToJson(const render::Material& m) {
  return {{"name", m.name},
          {"base_color", {m.base_color.x(), m.base_color.y(), m.base_color.z()}},
          {"specular", m.specular},
          {"shininess", m.shininess},
          {"wrap", m.wrap},
          {"texture", m.texture},
          {"double_sided", m.double_sided}};
}

}  // namespace

/// Reads and writes FaceModel's private state (it is FaceModel's friend).
class FaceModelFile {
 public:
  static void Save(const FaceModel& m, const std::filesystem::path& path);
  static FaceModel Load(const std::filesystem::path& path);

 private:
  static FaceModel Parse(const std::string& file, const std::vector<std::uint8_t>& bytes);
  static FaceModel ParseFormat1(const std::string& file, const std::vector<std::uint8_t>& bytes,
                                std::size_t data_start, const json& header);
};

void FaceModelFile::Save(const FaceModel& m, const std::filesystem::path& path) {
  const render::MeshTopology& t = m.topology_;
  ArrayWriter arrays;
  arrays.AddVector("mean", m.mean_);
  arrays.AddMatrix("components", m.components_);
  arrays.AddVector("component_variance", m.variance_);
  arrays.AddMatrix("posture_coefficients", m.posture_coeffs_);
  arrays.AddMatrix("estimator", m.estimator_);
  arrays.AddVector("face_marker_mean", m.marker_mean_);
  arrays.AddMatrix("marker_basis", m.marker_basis_);

  std::vector<std::uint32_t> triangles;
  json parts = json::array();
  for (const render::MeshPart& part : t.parts) {
    triangles.insert(triangles.end(), part.triangles.begin(), part.triangles.end());
    parts.push_back({{"name", part.name}, {"material", part.material}, {"triangle_count", part.triangles.size() / 3}});
  }
  arrays.Add("triangles", triangles.data(), {3, std::int64_t(triangles.size() / 3)}, "column-major");
  if (t.uvs.cols() > 0) arrays.Add("uvs", t.uvs.data(), {2, t.uvs.cols()}, "column-major");
  json textures = json::array();
  for (std::size_t i = 0; i < t.textures.size(); ++i) {
    const render::Image& im = t.textures[i];
    textures.push_back({{"width", im.width}, {"height", im.height}});
    arrays.Add("texture" + std::to_string(i), im.rgb.data(), {im.height, im.width, 3}, "row-major");
  }
  json materials = json::array();
  for (const render::Material& mat : t.materials) materials.push_back(MaterialToJson(mat));

  std::vector<std::uint32_t> rows, cols;
  std::vector<double> values;
  const auto& w = m.derived_.weights;
  for (int r = 0; r < w.outerSize(); ++r) {
    for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(w, r); it; ++it) {
      rows.push_back(static_cast<std::uint32_t>(it.row()));
      cols.push_back(static_cast<std::uint32_t>(it.col()));
      values.push_back(it.value());
    }
  }
  const std::int64_t nnz = static_cast<std::int64_t>(values.size());
  arrays.Add("derived_rows", rows.data(), {nnz}, "column-major");
  arrays.Add("derived_cols", cols.data(), {nnz}, "column-major");
  arrays.Add("derived_values", values.data(), {nnz}, "column-major");

  json markers = json::array();
  for (const MarkerBinding& b : m.markers_) {
    markers.push_back({{"name", b.name},
                       {"role", std::string(corpus::ToString(b.role))},
                       {"vertices", b.vertices},
                       {"weights", b.weights}});
  }
  // nlohmann/json prints doubles in the shortest form that reads back to the same bits, so
  // the scalars here round-trip exactly like the binary arrays.
  const json header = {
      {"format", "viaface face model"},
      {"name", m.name_},
      {"units_note", m.units_note_},
      {"posture_names", m.posture_names_},
      {"vertex_count", m.vertex_count()},
      {"component_count", m.component_count()},
      {"derived_count", m.derived_.count()},
      {"face_marker_count", m.marker_mean_.size() / 3},
      {"total_variance", m.total_variance_},
      {"markers", markers},
      {"estimator",
       {{"kind", std::string(ToString(m.estimator_kind_))},
        {"ridge_relative", m.ridge_relative_},
        {"pinv_tolerance", m.pinv_tolerance_}}},
      {"topology",
       {{"vertex_count", t.vertex_count},
        {"parts", parts},
        {"materials", materials},
        {"has_uvs", t.uvs.cols() > 0},
        {"textures", textures}}},
      {"data_bytes", arrays.data().size()},
      {"arrays", arrays.arrays()},
  };
  const std::string text = header.dump();

  std::vector<std::uint8_t> bytes;
  bytes.reserve(kPreambleBytes + text.size() + arrays.data().size() + kChecksumBytes);
  bytes.insert(bytes.end(), kMagic.begin(), kMagic.end());
  AppendRaw(bytes, kFormatVersion);
  AppendRaw(bytes, std::uint32_t{0});
  AppendRaw(bytes, static_cast<std::uint64_t>(text.size()));
  bytes.insert(bytes.end(), text.begin(), text.end());
  bytes.insert(bytes.end(), arrays.data().begin(), arrays.data().end());
  AppendRaw(bytes, Crc32(bytes.data(), bytes.size()));

  base::AtomicOutputFile out(path);
  std::ofstream stream(out.temp_path(), std::ios::binary);
  stream.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  stream.close();
  if (!stream) throw InputError(path.string(), "", "cannot write the face-model file");
  out.Commit();
}

FaceModel FaceModelFile::Load(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::ifstream stream(path, std::ios::binary);
  if (!stream) throw InputError(file, "", "cannot open the face-model file");
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(stream)), std::istreambuf_iterator<char>());
  if (stream.bad()) throw InputError(file, "", "cannot read the face-model file");
  return Parse(file, bytes);
}

FaceModel FaceModelFile::Parse(const std::string& file, const std::vector<std::uint8_t>& bytes) {
  const std::size_t size = bytes.size();
  if (size < kMagic.size() && (size == 0 || std::memcmp(bytes.data(), kMagic.data(), size) == 0)) {
    throw InputError(file, "byte offset " + std::to_string(size), "truncated: the file ends inside its magic number");
  }
  if (size < kMagic.size() || std::memcmp(bytes.data(), kMagic.data(), kMagic.size()) != 0) {
    throw InputError(file, "byte offset 0", "not a viaface face-model file (no \"VIAFACE\\0FACEMODL\" magic)");
  }
  if (size < kPreambleBytes + kChecksumBytes) {
    throw InputError(file, "byte offset " + std::to_string(size),
                     "truncated: the file ends inside its " + std::to_string(kPreambleBytes) + "-byte preamble");
  }
  const auto version = ReadRaw<std::uint32_t>(bytes, 16);
  if (version > kFormatVersion) {
    throw InputError(file, "byte offset 16",
                     "was written by a newer viaface (format " + std::to_string(version) + "); this build reads format " +
                         std::to_string(kFormatVersion));
  }
  if (version < 1) throw InputError(file, "byte offset 16", "format version 0 does not exist");
  const auto flags = ReadRaw<std::uint32_t>(bytes, 20);
  if (flags != 0) {
    throw InputError(file, "byte offset 20", "unknown flags " + std::to_string(flags) + " (format 1 defines none)");
  }
  const auto header_bytes = ReadRaw<std::uint64_t>(bytes, 24);
  if (header_bytes > size - kPreambleBytes - kChecksumBytes) {
    throw InputError(file, "byte offset 24",
                     "truncated: the " + std::to_string(header_bytes) + "-byte JSON header runs past the end of the file (" +
                         std::to_string(size) + " bytes)");
  }
  const std::size_t data_start = kPreambleBytes + header_bytes;
  json header;
  const bool header_parsed = [&] {
    header = json::parse(bytes.begin() + kPreambleBytes, bytes.begin() + data_start, nullptr, false);
    return !header.is_discarded() && header.is_object();
  }();
  // A file cut short fails the checksum too, but saying "truncated" and where helps more.
  if (header_parsed && header.contains("data_bytes") && header["data_bytes"].is_number_unsigned()) {
    const std::uint64_t data_bytes = header["data_bytes"].get<std::uint64_t>();
    const std::uint64_t expected = data_start + data_bytes + kChecksumBytes;
    if (size < expected) {
      throw InputError(file, "byte offset " + std::to_string(size),
                       "truncated: the header describes " + std::to_string(expected) + " bytes, the file has " +
                           std::to_string(size));
    }
    if (size > expected) {
      throw InputError(file, "byte offset " + std::to_string(expected),
                       std::to_string(size - expected) + " unexpected bytes after the checksum");
    }
  }
  const auto stored_crc = ReadRaw<std::uint32_t>(bytes, size - kChecksumBytes);
  const std::uint32_t crc = Crc32(bytes.data(), size - kChecksumBytes);
  if (stored_crc != crc) {
    char text[96];
    std::snprintf(text, sizeof text, "checksum mismatch (stored %08x, computed %08x): the file is corrupt", stored_crc,
                  crc);
    throw InputError(file, "byte offset " + std::to_string(size - kChecksumBytes), text);
  }
  if (!header_parsed) throw InputError(file, "byte offset 32", "the JSON header is not a valid JSON object");
  switch (version) {
    // Older formats, when there are any, get their own reader here that fills the same model.
    case 1:
      return ParseFormat1(file, bytes, data_start, header);
  }
  throw InputError(file, "byte offset 16", "format " + std::to_string(version) + " has no reader");
}

FaceModel FaceModelFile::ParseFormat1(const std::string& file, const std::vector<std::uint8_t>& bytes,
                                      std::size_t data_start, const json& h) {
  const std::size_t data_bytes = bytes.size() - kChecksumBytes - data_start;
  Reader r(file, bytes, data_start, data_bytes);
  if (r.Value<std::uint64_t>(h, "data_bytes") != data_bytes) {
    r.Fail("header field 'data_bytes'", "does not match the file length");
  }
  r.IndexArrays(r.Get(h, "arrays", ""));

  FaceModel m;
  m.name_ = r.Value<std::string>(h, "name");
  m.units_note_ = r.Value<std::string>(h, "units_note");
  m.posture_names_ = r.Value<std::vector<std::string>>(h, "posture_names");
  const auto n = r.Value<std::int64_t>(h, "vertex_count");
  const auto c = r.Value<std::int64_t>(h, "component_count");
  const auto d = r.Value<std::int64_t>(h, "derived_count");
  const auto mf = r.Value<std::int64_t>(h, "face_marker_count");
  const auto k = static_cast<std::int64_t>(m.posture_names_.size());
  if (n < 1) r.Fail("header field 'vertex_count'", "must be positive");
  if (c < 1 || c >= std::max<std::int64_t>(k, 1)) r.Fail("header field 'component_count'", "must be 1 … K − 1");
  if (d < 0) r.Fail("header field 'derived_count'", "must not be negative");
  m.total_variance_ = r.Value<double>(h, "total_variance");
  if (!(m.total_variance_ > 0.0)) r.Fail("header field 'total_variance'", "must be positive");

  const json& markers = r.Get(h, "markers", "");
  if (!markers.is_array()) r.Fail("header field 'markers'", "is not a list");
  for (std::size_t i = 0; i < markers.size(); ++i) {
    const std::string where = "markers[" + std::to_string(i) + "].";
    MarkerBinding b;
    b.name = r.Value<std::string>(markers[i], "name", where);
    const auto role = r.Value<std::string>(markers[i], "role", where);
    if (role != "face" && role != "head") r.Fail("header field '" + where + "role'", "is '" + role + "'");
    b.role = role == "face" ? corpus::MarkerRole::kFace : corpus::MarkerRole::kHead;
    b.vertices = r.Value<std::array<int, 3>>(markers[i], "vertices", where);
    b.weights = r.Value<std::array<double, 3>>(markers[i], "weights", where);
    for (int v : b.vertices) {
      if (v < 0 || v >= n) r.Fail("header field '" + where + "vertices'", "vertex " + std::to_string(v) + " is out of range");
    }
    m.markers_.push_back(std::move(b));
  }
  if (static_cast<std::int64_t>(m.FaceMarkerIndices().size()) != mf) {
    r.Fail("header field 'face_marker_count'", "does not match the marker list");
  }

  const json& est = r.Get(h, "estimator", "");
  const auto kind = r.Value<std::string>(est, "kind", "estimator.");
  if (kind == "ridge") {
    m.estimator_kind_ = EstimatorKind::kRidge;
  } else if (kind == "pseudo_inverse") {
    m.estimator_kind_ = EstimatorKind::kPseudoInverse;
  } else {
    r.Fail("header field 'estimator.kind'", "is '" + kind + "'");
  }
  m.ridge_relative_ = r.Value<double>(est, "ridge_relative", "estimator.");
  m.pinv_tolerance_ = r.Value<double>(est, "pinv_tolerance", "estimator.");

  m.mean_ = r.Vector("mean", 3 * n);
  m.components_ = r.Matrix("components", 3 * n, c);
  m.variance_ = r.Vector("component_variance", c);
  m.posture_coeffs_ = r.Matrix("posture_coefficients", c, k);
  m.estimator_ = r.Matrix("estimator", c, 3 * mf);
  m.marker_mean_ = r.Vector("face_marker_mean", 3 * mf);
  m.marker_basis_ = r.Matrix("marker_basis", 3 * mf, c);

  render::MeshTopology& t = m.topology_;
  const json& topo = r.Get(h, "topology", "");
  t.vertex_count = r.Value<int>(topo, "vertex_count", "topology.");
  if (t.vertex_count != n + d) r.Fail("header field 'topology.vertex_count'", "is not vertex_count + derived_count");
  const json& materials = r.Get(topo, "materials", "topology.");
  if (!materials.is_array()) r.Fail("header field 'topology.materials'", "is not a list");
  for (std::size_t i = 0; i < materials.size(); ++i) {
    const std::string where = "topology.materials[" + std::to_string(i) + "].";
    render::Material mat;
    mat.name = r.Value<std::string>(materials[i], "name", where);
    const auto color = r.Value<std::array<float, 3>>(materials[i], "base_color", where);
    mat.base_color = Eigen::Vector3f(color[0], color[1], color[2]);
    mat.specular = r.Value<float>(materials[i], "specular", where);
    mat.shininess = r.Value<float>(materials[i], "shininess", where);
    mat.wrap = r.Value<float>(materials[i], "wrap", where);
    mat.texture = r.Value<int>(materials[i], "texture", where);
    mat.double_sided = r.Value<bool>(materials[i], "double_sided", where);
    t.materials.push_back(std::move(mat));
  }
  const json& parts = r.Get(topo, "parts", "topology.");
  if (!parts.is_array()) r.Fail("header field 'topology.parts'", "is not a list");
  std::int64_t triangle_count = 0;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const std::string where = "topology.parts[" + std::to_string(i) + "].";
    render::MeshPart part;
    part.name = r.Value<std::string>(parts[i], "name", where);
    part.material = r.Value<int>(parts[i], "material", where);
    if (part.material < 0 || part.material >= static_cast<int>(t.materials.size())) {
      r.Fail("header field '" + where + "material'", "material " + std::to_string(part.material) + " does not exist");
    }
    const auto count = r.Value<std::int64_t>(parts[i], "triangle_count", where);
    if (count < 0) r.Fail("header field '" + where + "triangle_count'", "is negative");
    r.CheckFits("triangles", {3, triangle_count + count}, sizeof(std::uint32_t));
    part.triangles.resize(3 * count);
    triangle_count += count;
    t.parts.push_back(std::move(part));
  }
  std::vector<std::uint32_t> triangles(3 * triangle_count);
  r.Read("triangles", {3, triangle_count}, triangles.data());
  std::size_t at = 0;
  for (render::MeshPart& part : t.parts) {
    for (std::uint32_t& v : part.triangles) {
      v = triangles[at++];
      if (v >= static_cast<std::uint32_t>(t.vertex_count)) {
        r.Fail("array 'triangles'", "vertex index " + std::to_string(v) + " is out of range");
      }
    }
  }
  if (r.Value<bool>(topo, "has_uvs", "topology.")) {
    r.CheckFits("uvs", {2, t.vertex_count}, sizeof(float));
    t.uvs.resize(2, t.vertex_count);
    r.Read("uvs", {2, t.vertex_count}, t.uvs.data());
  }
  const json& textures = r.Get(topo, "textures", "topology.");
  if (!textures.is_array()) r.Fail("header field 'topology.textures'", "is not a list");
  for (std::size_t i = 0; i < textures.size(); ++i) {
    const std::string where = "topology.textures[" + std::to_string(i) + "].";
    render::Image im;
    im.width = r.Value<int>(textures[i], "width", where);
    im.height = r.Value<int>(textures[i], "height", where);
    if (im.width < 0 || im.height < 0) r.Fail("header field '" + where + "width'", "texture size is negative");
    r.CheckFits("texture" + std::to_string(i), {im.height, im.width, 3}, 1);
    im.rgb.resize(std::size_t(im.width) * im.height * 3);
    r.Read("texture" + std::to_string(i), {im.height, im.width, 3}, im.rgb.data());
    t.textures.push_back(std::move(im));
  }
  for (const render::Material& mat : t.materials) {
    if (mat.texture < -1 || mat.texture >= static_cast<int>(t.textures.size())) {
      r.Fail("material '" + mat.name + "'", "texture " + std::to_string(mat.texture) + " does not exist");
    }
  }

  // The derived weights: triplets, row-major order as written.
  const json* nnz_shape = nullptr;
  for (const json& a : r.Get(h, "arrays", "")) {
    if (a.value("name", "") == "derived_values") nnz_shape = &a;
  }
  if (nnz_shape == nullptr) r.Fail("header field 'arrays'", "array 'derived_values' is missing");
  const auto shape = r.Value<std::vector<std::int64_t>>(*nnz_shape, "shape", "derived_values.");
  if (shape.size() != 1 || shape[0] < 0) r.Fail("array 'derived_values'", "is not a list of values");
  const std::int64_t nnz = shape[0];
  r.CheckFits("derived_values", {nnz}, sizeof(double));
  std::vector<std::uint32_t> rows(nnz), cols(nnz);
  std::vector<double> values(nnz);
  r.Read("derived_rows", {nnz}, rows.data());
  r.Read("derived_cols", {nnz}, cols.data());
  r.Read("derived_values", {nnz}, values.data());
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(nnz);
  for (std::int64_t i = 0; i < nnz; ++i) {
    if (rows[i] >= d || cols[i] >= n) {
      r.Fail("array 'derived_rows'", "entry " + std::to_string(i) + " is outside the " + std::to_string(d) + " × " +
                                         std::to_string(n) + " weights");
    }
    triplets.emplace_back(rows[i], cols[i], values[i]);
  }
  m.derived_.weights.resize(d, d > 0 ? n : 0);
  m.derived_.weights.setFromTriplets(triplets.begin(), triplets.end());
  return m;
}

FaceModel FaceModel::Load(const std::filesystem::path& path) { return FaceModelFile::Load(path); }

void FaceModel::Save(const std::filesystem::path& path) const { FaceModelFile::Save(*this, path); }

}  // namespace viaface::face
