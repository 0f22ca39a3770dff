// The one binary container of our files (.vfm face models, .codex, .acm acoustic models): a magic
// and a kind tag, the kind's format version, a JSON header, typed arrays back to back, a CRC-32.
//
// Layout (little-endian; the .vfm layout of format 1, generalised):
//   byte 0    "VIAFACE\0"
//   byte 8    the kind's 8-byte tag ("FACEMODL", "VIACODEX", "ACOUSTIC")
//   byte 16   u32 format version of the kind
//   byte 20   u32 flags (0: none are defined)
//   byte 24   u64 length L of the JSON header
//   byte 32   the JSON header: L bytes of UTF-8, one object as nlohmann/json's compact dump writes
//             it (keys sorted, no spaces, doubles in their shortest round-trip form), holding the
//             kind's fields, "data_bytes" and "arrays": per array {name, dtype (f64 f32 u32 u16
//             u8), shape, order (column-major / row-major), offset from byte 32 + L, bytes}
//   32 + L    the arrays, back to back in the order of "arrays"
//   end − 4   u32 CRC-32 (zlib's) of every byte before it
//
// Canonical: a file the reader accepts re-encodes to exactly its own bytes. The container refuses
// a header that is not its own compact dump, arrays that are not back to back in header order,
// and, in Finish(), any header field or array the kind did not read; typed field reads refuse
// what the writer would print differently (an integer where a double belongs, a double that is
// not a float32 where a float32 belongs).
//
// Not on it: the .vpt via-point bitstream (codex/viapoint_stream.h). It is a transmission
// bitstream whose point is to carry a face in < 100 bits/s; its header is a few bytes, and a
// JSON header of names and shapes would outweigh the motion it carries.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace viaface::base {

/// A file format of ours before the container, recognised by its own 8-byte magic so that it is
/// refused with the kind's rebuild hint.
struct LegacyMagic {
  std::string_view magic;  // 8 bytes, e.g. "VIAFCODX"
  std::uint32_t format = 1;
};

/// What one kind of file is: its tag, the format versions this build reads, and how to get a
/// file this build reads when it meets an older one.
struct ContainerKind {
  std::string_view tag;   // exactly 8 bytes, bytes 8-15 of the file
  std::string_view what;  // for messages: "face-model file", "codex file", …
  std::uint32_t version = 1;         // the format this build writes (and the newest it reads)
  std::uint32_t oldest_version = 1;  // the oldest format it reads (≤ version)
  /// Said for an older format: "rebuild it with `viaface codex build CORPUS -o FILE`; …".
  std::string_view rebuild_hint = {};
  std::span<const LegacyMagic> legacy = {};  // earlier formats with a magic of their own
};

enum class ArrayOrder { kColumnMajor, kRowMajor };

/// The element types of the arrays, by their name in the header.
template <class T>
struct ContainerDtype;
template <>
struct ContainerDtype<double> {
  static constexpr std::string_view name = "f64";
};
template <>
struct ContainerDtype<float> {
  static constexpr std::string_view name = "f32";
};
template <>
struct ContainerDtype<std::uint32_t> {
  static constexpr std::string_view name = "u32";
};
template <>
struct ContainerDtype<std::uint16_t> {
  static constexpr std::string_view name = "u16";
};
template <>
struct ContainerDtype<std::uint8_t> {
  static constexpr std::string_view name = "u8";
};

/// Collects the arrays of one file, then encodes or writes it with the kind's header fields.
///
///   ContainerWriter w;
///   w.AddMatrix("components", m);                      // f64, shape [rows, cols], column-major
///   w.Add<std::uint8_t>("texture0", rgb, {h, w, 3}, ArrayOrder::kRowMajor);
///   w.Write(path, kFaceModelKind, {{"name", name}, …});
class ContainerWriter {
 public:
  /// values.size() must be the product of shape (checked; std::invalid_argument otherwise).
  template <class T>
  void Add(std::string name, std::span<const T> values, std::vector<std::uint64_t> shape,
           ArrayOrder order = ArrayOrder::kColumnMajor) {
    AddBytes(std::move(name), ContainerDtype<T>::name, sizeof(T), values.data(), values.size(), std::move(shape),
             order);
  }
  /// f64, shape [rows, cols], column-major (Eigen's own order).
  void AddMatrix(std::string name, const Eigen::MatrixXd& m);
  /// f64, shape [size].
  void AddVector(std::string name, const Eigen::VectorXd& v);

  /// The whole file. `header` is an object of the kind's fields; "data_bytes" and "arrays" are
  /// added here and must not be among them. Throws std::invalid_argument for a header holding a
  /// non-finite number or a string that is not UTF-8 (neither would read back).
  std::vector<std::uint8_t> Encode(const ContainerKind& kind, nlohmann::json header) const;
  /// Encode, then written atomically (base::WriteFileAtomically; InputError naming `path`).
  void Write(const std::filesystem::path& path, const ContainerKind& kind, nlohmann::json header) const;

 private:
  void AddBytes(std::string name, std::string_view dtype, std::size_t element_bytes, const void* data,
                std::size_t count, std::vector<std::uint64_t> shape, ArrayOrder order);

  std::vector<std::uint8_t> data_;
  nlohmann::json arrays_ = nlohmann::json::array();
};

class ContainerReader;

/// One object of the header, read field by field. Every read marks the field as read (for
/// ContainerReader::Finish); every failure is InputError(file, "header field 'PATH'", cause),
/// PATH like "markers[3].role".
class HeaderFields {
 public:
  /// The field as T, strictly: bool, std::string, int, std::int64_t, std::uint32_t,
  /// std::uint64_t (integers, range-checked), double (a JSON double), float (a JSON double that
  /// is a float32), std::vector<std::string | double>, std::array<int | float | double, 3>.
  /// "is missing" or "is a string, expected a float64 number".
  template <class T>
  T Get(std::string_view key) const;
  /// True if the field is there and null (it is then marked as read).
  bool IsNull(std::string_view key) const;
  HeaderFields Object(std::string_view key) const;
  /// A list of objects ("is not a list", "header field 'markers[2]'": "is not an object").
  std::vector<HeaderFields> Objects(std::string_view key) const;

  /// "header field 'PATH.key'" — for the kind's own checks of a value it read.
  std::string Place(std::string_view key) const;
  [[noreturn]] void Fail(std::string_view key, const std::string& cause) const;

 private:
  friend class ContainerReader;
  HeaderFields(ContainerReader& reader, const nlohmann::json& object, std::string path);
  const nlohmann::json& Field(std::string_view key) const;
  std::string Path(std::string_view key) const;

  ContainerReader* reader_;
  const nlohmann::json* object_;
  std::string path_;  // "" for the top level, "topology.parts[2]" below it
};

/// Checks a file of one kind on construction (every refusal an InputError naming the file and a
/// place: "byte offset 16", "header field 'data_bytes'", "array 'mean'"), then hands out its
/// header fields and arrays; Finish() refuses whatever the kind did not read.
///
///   ContainerReader r(path, kFaceModelKind);
///   HeaderFields h = r.Header();
///   const auto n = h.Get<std::int64_t>("vertex_count");
///   Eigen::VectorXd mean = r.ReadVector("mean", 3 * n);
///   r.Finish();
class ContainerReader {
 public:
  /// The bytes must outlive the reader (arrays are read from them).
  ContainerReader(std::span<const std::uint8_t> bytes, std::string file, const ContainerKind& kind);
  /// Reads the whole file first (base::ReadWholeFile's errors: "no such file", …).
  ContainerReader(const std::filesystem::path& path, const ContainerKind& kind);
  ContainerReader(const ContainerReader&) = delete;
  ContainerReader& operator=(const ContainerReader&) = delete;

  const std::string& file() const { return file_; }
  std::uint32_t version() const { return version_; }
  /// The kind's fields (data_bytes and arrays are the container's).
  HeaderFields Header() { return HeaderFields(*this, header_, ""); }
  [[noreturn]] void Fail(const std::string& place, const std::string& cause) const;

  /// The stored shape of an array ("header field 'arrays'": "array 'x' is missing").
  std::vector<std::uint64_t> ArrayShape(std::string_view name) const;
  /// The array's values, after checking its dtype, its shape and its order against the
  /// expected ones (a negative expected size is simply a mismatch). Nothing is allocated for a
  /// mismatch, and a stored shape was checked on construction to fit in the file.
  template <class T>
  std::vector<T> ReadArray(std::string_view name, const std::vector<std::int64_t>& shape,
                           ArrayOrder order = ArrayOrder::kColumnMajor) {
    const std::span<const std::uint8_t> bytes = ArrayBytes(name, ContainerDtype<T>::name, shape, order);
    std::vector<T> values(bytes.size() / sizeof(T));
    if (!bytes.empty()) std::memcpy(values.data(), bytes.data(), bytes.size());
    return values;
  }
  Eigen::MatrixXd ReadMatrix(std::string_view name, std::int64_t rows, std::int64_t cols);  // f64, column-major
  Eigen::VectorXd ReadVector(std::string_view name, std::int64_t size);                     // f64

  /// Refuses a header field or an array that no read asked for ("is not a field of a format-2
  /// codex file"): it would not survive re-encoding, so the file would not be canonical.
  void Finish() const;

 private:
  friend class HeaderFields;
  struct Array {
    std::string dtype;
    std::vector<std::uint64_t> shape;
    ArrayOrder order;
    std::size_t offset, bytes;  // from the start of the array section
  };
  struct ObjectReads {
    std::string path;
    std::set<std::string, std::less<>> keys;
  };

  void Parse();
  void CheckPreamble();
  void CheckCanonicalHeader(std::size_t header_bytes) const;
  void IndexArrays();
  const Array& Find(std::string_view name) const;
  std::span<const std::uint8_t> ArrayBytes(std::string_view name, std::string_view dtype,
                                           const std::vector<std::int64_t>& shape, ArrayOrder order);
  [[noreturn]] void FailOlder(const std::string& place, std::uint32_t format) const;
  void MarkRead(const nlohmann::json& object, const std::string& path, std::string_view key);

  std::string owned_;  // the file's bytes when the reader read it
  std::span<const std::uint8_t> bytes_;
  std::string file_;
  const ContainerKind& kind_;
  std::uint32_t version_ = 0;
  nlohmann::json header_;
  std::size_t data_start_ = 0, data_bytes_ = 0;
  std::map<std::string, Array, std::less<>> arrays_;
  std::vector<std::string> array_order_;
  std::set<std::string, std::less<>> arrays_read_;
  std::map<const nlohmann::json*, ObjectReads> reads_;
};

}  // namespace viaface::base
