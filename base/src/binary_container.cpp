// The binary container (binary_container.h has the layout): the writer, the reader's checks in
// the order they run, the strict typed reads of header fields.
#include "viaface/base/binary_container.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "viaface/base/atomic_output_file.h"
#include "viaface/base/checksum.h"
#include "viaface/base/error.h"
#include "viaface/base/file_reading.h"

namespace viaface::base {
namespace {

using nlohmann::json;

static_assert(std::endian::native == std::endian::little,
              "the binary container is little-endian and written with raw copies");

constexpr std::string_view kMagic("VIAFACE\0", 8);
constexpr std::size_t kTagBytes = 8;
constexpr std::size_t kPreambleBytes = 32;  // magic, tag, version, flags, header length
constexpr std::size_t kChecksumBytes = 4;
constexpr std::size_t kVersionAt = 16, kFlagsAt = 20, kHeaderLengthAt = 24;

template <class T>
T ReadRaw(std::span<const std::uint8_t> bytes, std::size_t offset) {
  T value;
  std::memcpy(&value, bytes.data() + offset, sizeof(T));
  return value;
}

std::string ByteOffset(std::size_t offset) { return "byte offset " + std::to_string(offset); }

std::size_t DtypeBytes(std::string_view dtype) {
  if (dtype == "f64") return 8;
  if (dtype == "f32" || dtype == "u32") return 4;
  if (dtype == "u16") return 2;
  if (dtype == "u8") return 1;
  return 0;
}

const char* OrderName(ArrayOrder order) { return order == ArrayOrder::kColumnMajor ? "column-major" : "row-major"; }

template <class Int>
std::string ShapeText(const std::vector<Int>& shape) {
  std::string text = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) text += (i > 0 ? ", " : "") + std::to_string(shape[i]);
  return text + "]";
}

/// The tag bytes for a message, with anything unprintable escaped.
std::string PrintableTag(std::span<const std::uint8_t> tag) {
  std::string text;
  for (std::uint8_t c : tag) {
    if (c >= 0x20 && c < 0x7f && c != '"' && c != '\\') {
      text += static_cast<char>(c);
    } else {
      char escaped[8];
      std::snprintf(escaped, sizeof escaped, "\\x%02x", c);
      text += escaped;
    }
  }
  return text;
}

/// Refuses what nlohmann/json would print as null (NaN, ±inf), naming where it is.
void CheckFinite(const json& value, const std::string& path) {
  if (value.is_number_float() && !std::isfinite(value.get<double>())) {
    throw std::invalid_argument("binary container: header field '" + path + "' is not a finite number");
  }
  if (value.is_object()) {
    for (const auto& [key, item] : value.items()) CheckFinite(item, path.empty() ? key : path + "." + key);
  } else if (value.is_array()) {
    for (std::size_t i = 0; i < value.size(); ++i) CheckFinite(value[i], path + "[" + std::to_string(i) + "]");
  }
}

/// What a JSON value is, for "is …, expected …".
std::string Describe(const json& j) {
  switch (j.type()) {
    case json::value_t::null: return "null";
    case json::value_t::boolean: return "a boolean";
    case json::value_t::string: return "a string";
    case json::value_t::array: return "a list";
    case json::value_t::object: return "an object";
    case json::value_t::number_float: return "the double " + j.dump();
    case json::value_t::number_integer:
    case json::value_t::number_unsigned: return "the integer " + j.dump();
    default: return j.type_name();
  }
}

/// Strict conversions: a JSON value becomes T only if writing T back prints the same text.
template <class T>
struct Strict;

template <>
struct Strict<bool> {
  static std::string Expected() { return "true or false"; }
  static bool Convert(const json& j, bool& out) {
    if (!j.is_boolean()) return false;
    out = j.get<bool>();
    return true;
  }
};
template <>
struct Strict<std::string> {
  static std::string Expected() { return "a string"; }
  static bool Convert(const json& j, std::string& out) {
    if (!j.is_string()) return false;
    out = j.get<std::string>();
    return true;
  }
};
template <>
struct Strict<double> {
  static std::string Expected() { return "a float64 number (with a decimal point)"; }
  static bool Convert(const json& j, double& out) {
    if (!j.is_number_float()) return false;
    out = j.get<double>();
    return true;
  }
};
template <>
struct Strict<float> {
  static std::string Expected() { return "a float32 number"; }
  static bool Convert(const json& j, float& out) {
    if (!j.is_number_float()) return false;
    const double value = j.get<double>();
    out = static_cast<float>(value);
    return static_cast<double>(out) == value;
  }
};
template <class Int>
  requires std::is_integral_v<Int> && (!std::is_same_v<Int, bool>)
struct Strict<Int> {
  static std::string Expected() {
    return "an integer in [" + std::to_string(std::numeric_limits<Int>::min()) + ", " +
           std::to_string(std::numeric_limits<Int>::max()) + "]";
  }
  static bool Convert(const json& j, Int& out) {
    if (j.is_number_unsigned()) {
      const auto value = j.get<std::uint64_t>();
      if (value > static_cast<std::uint64_t>(std::numeric_limits<Int>::max())) return false;
      out = static_cast<Int>(value);
      return true;
    }
    if (!j.is_number_integer()) return false;
    const auto value = j.get<std::int64_t>();  // negative here: non-negative ones parse as unsigned
    if constexpr (std::is_unsigned_v<Int>) {
      return false;
    } else {
      if (value < static_cast<std::int64_t>(std::numeric_limits<Int>::min())) return false;
      out = static_cast<Int>(value);
      return true;
    }
  }
};
template <class Element>
struct Strict<std::vector<Element>> {
  static std::string Expected() { return "a list, each " + Strict<Element>::Expected(); }
  static bool Convert(const json& j, std::vector<Element>& out) {
    if (!j.is_array()) return false;
    out.resize(j.size());
    for (std::size_t i = 0; i < j.size(); ++i) {
      if (!Strict<Element>::Convert(j[i], out[i])) return false;
    }
    return true;
  }
};
template <class Element, std::size_t N>
struct Strict<std::array<Element, N>> {
  static std::string Expected() { return "a list of " + std::to_string(N) + ", each " + Strict<Element>::Expected(); }
  static bool Convert(const json& j, std::array<Element, N>& out) {
    if (!j.is_array() || j.size() != N) return false;
    for (std::size_t i = 0; i < N; ++i) {
      if (!Strict<Element>::Convert(j[i], out[i])) return false;
    }
    return true;
  }
};

}  // namespace

// ---------------------------------------------------------------------------------------------
// Writing

void ContainerWriter::AddBytes(std::string name, std::string_view dtype, std::size_t element_bytes, const void* data,
                               std::size_t count, std::vector<std::uint64_t> shape, ArrayOrder order) {
  std::uint64_t elements = 1;
  for (std::uint64_t s : shape) elements *= s;
  if (elements != count) {
    throw std::invalid_argument("binary container: array '" + name + "' has " + std::to_string(count) +
                                " values for shape " + ShapeText(shape));
  }
  const std::size_t offset = data_.size(), bytes = count * element_bytes;
  const auto* p = static_cast<const std::uint8_t*>(data);
  if (bytes > 0) data_.insert(data_.end(), p, p + bytes);
  arrays_.push_back({{"name", std::move(name)},
                     {"dtype", dtype},
                     {"shape", std::move(shape)},
                     {"order", OrderName(order)},
                     {"offset", offset},
                     {"bytes", bytes}});
}

void ContainerWriter::AddMatrix(std::string name, const Eigen::MatrixXd& m) {
  Add<double>(std::move(name), std::span(m.data(), static_cast<std::size_t>(m.size())),
              {static_cast<std::uint64_t>(m.rows()), static_cast<std::uint64_t>(m.cols())});
}

void ContainerWriter::AddVector(std::string name, const Eigen::VectorXd& v) {
  Add<double>(std::move(name), std::span(v.data(), static_cast<std::size_t>(v.size())),
              {static_cast<std::uint64_t>(v.size())});
}

std::vector<std::uint8_t> ContainerWriter::Encode(const ContainerKind& kind, json header) const {
  if (kind.tag.size() != kTagBytes) throw std::logic_error("binary container: a kind tag has 8 bytes");
  if (header.is_null()) header = json::object();  // `{}` converts to null
  if (!header.is_object() || header.contains("data_bytes") || header.contains("arrays")) {
    throw std::logic_error("binary container: the kind's header must be an object without data_bytes and arrays");
  }
  CheckFinite(header, "");
  header["data_bytes"] = data_.size();
  header["arrays"] = arrays_;
  std::string text;
  try {
    text = header.dump();
  } catch (const json::type_error& e) {
    throw std::invalid_argument(std::string("binary container: the header holds a string that is not UTF-8 (") +
                                e.what() + ")");
  }
  // Filled by memcpy at known offsets (vector::insert here sets off GCC 12's false
  // -Wstringop-overflow at -O3).
  std::vector<std::uint8_t> bytes(kPreambleBytes + text.size() + data_.size() + kChecksumBytes);
  std::uint8_t* at = bytes.data();
  const auto put = [&at](const void* source, std::size_t size) {
    if (size > 0) std::memcpy(at, source, size);
    at += size;
  };
  const std::uint32_t flags = 0;
  const std::uint64_t header_bytes = text.size();
  put(kMagic.data(), kMagic.size());
  put(kind.tag.data(), kTagBytes);
  put(&kind.version, sizeof kind.version);
  put(&flags, sizeof flags);
  put(&header_bytes, sizeof header_bytes);
  put(text.data(), text.size());
  put(data_.data(), data_.size());
  const std::uint32_t crc = Crc32(std::span(bytes).first(bytes.size() - kChecksumBytes));
  put(&crc, sizeof crc);
  return bytes;
}

void ContainerWriter::Write(const std::filesystem::path& path, const ContainerKind& kind, json header) const {
  const std::vector<std::uint8_t> bytes = Encode(kind, std::move(header));
  WriteFileAtomically(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

// ---------------------------------------------------------------------------------------------
// Header fields

HeaderFields::HeaderFields(ContainerReader& reader, const json& object, std::string path)
    : reader_(&reader), object_(&object), path_(std::move(path)) {
  reader_->reads_[object_].path = path_;
}

std::string HeaderFields::Path(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

std::string HeaderFields::Place(std::string_view key) const { return "header field '" + Path(key) + "'"; }

void HeaderFields::Fail(std::string_view key, const std::string& cause) const { reader_->Fail(Place(key), cause); }

const json& HeaderFields::Field(std::string_view key) const {
  const auto it = object_->find(key);
  if (it == object_->end()) Fail(key, "is missing");
  reader_->reads_[object_].keys.emplace(key);
  return *it;
}

template <class T>
T HeaderFields::Get(std::string_view key) const {
  const json& value = Field(key);
  T out{};
  if (!Strict<T>::Convert(value, out)) Fail(key, "is " + Describe(value) + ", expected " + Strict<T>::Expected());
  return out;
}

template bool HeaderFields::Get<bool>(std::string_view) const;
template std::string HeaderFields::Get<std::string>(std::string_view) const;
template int HeaderFields::Get<int>(std::string_view) const;
template std::int64_t HeaderFields::Get<std::int64_t>(std::string_view) const;
template std::uint32_t HeaderFields::Get<std::uint32_t>(std::string_view) const;
template std::uint64_t HeaderFields::Get<std::uint64_t>(std::string_view) const;
template double HeaderFields::Get<double>(std::string_view) const;
template float HeaderFields::Get<float>(std::string_view) const;
template std::vector<std::string> HeaderFields::Get<std::vector<std::string>>(std::string_view) const;
template std::vector<double> HeaderFields::Get<std::vector<double>>(std::string_view) const;
template std::vector<std::uint64_t> HeaderFields::Get<std::vector<std::uint64_t>>(std::string_view) const;
template std::array<int, 3> HeaderFields::Get<std::array<int, 3>>(std::string_view) const;
template std::array<float, 3> HeaderFields::Get<std::array<float, 3>>(std::string_view) const;
template std::array<double, 3> HeaderFields::Get<std::array<double, 3>>(std::string_view) const;

bool HeaderFields::IsNull(std::string_view key) const {
  const auto it = object_->find(key);
  if (it == object_->end() || !it->is_null()) return false;
  reader_->reads_[object_].keys.emplace(key);
  return true;
}

HeaderFields HeaderFields::Object(std::string_view key) const {
  const json& value = Field(key);
  if (!value.is_object()) Fail(key, "is " + Describe(value) + ", expected an object");
  return HeaderFields(*reader_, value, Path(key));
}

std::vector<HeaderFields> HeaderFields::Objects(std::string_view key) const {
  const json& list = Field(key);
  if (!list.is_array()) Fail(key, "is " + Describe(list) + ", expected a list of objects");
  const std::string path = Path(key);
  std::vector<HeaderFields> objects;
  objects.reserve(list.size());
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string item = path + "[" + std::to_string(i) + "]";
    if (!list[i].is_object()) reader_->Fail("header field '" + item + "'", "is " + Describe(list[i]) + ", expected an object");
    objects.push_back(HeaderFields(*reader_, list[i], item));
  }
  return objects;
}

// ---------------------------------------------------------------------------------------------
// Reading

ContainerReader::ContainerReader(std::span<const std::uint8_t> bytes, std::string file, const ContainerKind& kind)
    : bytes_(bytes), file_(std::move(file)), kind_(kind) {
  Parse();
}

ContainerReader::ContainerReader(const std::filesystem::path& path, const ContainerKind& kind)
    : owned_(ReadWholeFile(path)),
      bytes_(reinterpret_cast<const std::uint8_t*>(owned_.data()), owned_.size()),
      file_(path.string()),
      kind_(kind) {
  Parse();
}

void ContainerReader::Fail(const std::string& place, const std::string& cause) const {
  throw InputError(file_, place, cause);
}

void ContainerReader::FailOlder(const std::string& place, std::uint32_t format) const {
  std::string cause = "an older viaface " + std::string(kind_.what) + " (format " + std::to_string(format) + "); ";
  if (!kind_.rebuild_hint.empty()) {
    cause += kind_.rebuild_hint;
  } else {
    cause += "this build reads formats " + std::to_string(kind_.oldest_version) + " to " + std::to_string(kind_.version);
  }
  Fail(place, cause);
}

/// Magic, tag, version, flags: everything before the header length.
void ContainerReader::CheckPreamble() {
  const std::size_t size = bytes_.size();
  for (const LegacyMagic& legacy : kind_.legacy) {
    if (size >= legacy.magic.size() && std::memcmp(bytes_.data(), legacy.magic.data(), legacy.magic.size()) == 0) {
      FailOlder(ByteOffset(0), legacy.format);
    }
  }
  std::string magic(kMagic);
  magic += kind_.tag;
  const std::string shown = "\"VIAFACE\\0" + std::string(kind_.tag) + "\"";
  if (size < magic.size() && (size == 0 || std::memcmp(bytes_.data(), magic.data(), size) == 0)) {
    Fail(ByteOffset(size), "truncated: the file ends inside its magic number");
  }
  if (size < kMagic.size() || std::memcmp(bytes_.data(), kMagic.data(), kMagic.size()) != 0) {
    Fail(ByteOffset(0), "not a viaface " + std::string(kind_.what) + " (no " + shown + " magic)");
  }
  if (size < magic.size() || std::memcmp(bytes_.data() + kMagic.size(), kind_.tag.data(), kTagBytes) != 0) {
    // A file that ends inside another tag shows what it has of it (found by the fuzzer).
    const std::size_t tag_bytes = std::min(kTagBytes, size - kMagic.size());
    Fail(ByteOffset(kMagic.size()), "not a viaface " + std::string(kind_.what) + ": a viaface file of kind \"" +
                                        PrintableTag(bytes_.subspan(kMagic.size(), tag_bytes)) + "\", expected " +
                                        shown);
  }
  if (size < kPreambleBytes + kChecksumBytes) {
    Fail(ByteOffset(size),
         "truncated: the file ends inside its " + std::to_string(kPreambleBytes) + "-byte preamble");
  }
  version_ = ReadRaw<std::uint32_t>(bytes_, kVersionAt);
  if (version_ > kind_.version) {
    const std::string reads = kind_.oldest_version == kind_.version
                                  ? "format " + std::to_string(kind_.version)
                                  : "formats " + std::to_string(kind_.oldest_version) + " to " +
                                        std::to_string(kind_.version);
    Fail(ByteOffset(kVersionAt),
         "was written by a newer viaface (format " + std::to_string(version_) + "); this build reads " + reads);
  }
  if (version_ < 1) Fail(ByteOffset(kVersionAt), "format version 0 does not exist");
  if (version_ < kind_.oldest_version) FailOlder(ByteOffset(kVersionAt), version_);
  const auto flags = ReadRaw<std::uint32_t>(bytes_, kFlagsAt);
  if (flags != 0) {
    Fail(ByteOffset(kFlagsAt), "unknown flags " + std::to_string(flags) + " (format " + std::to_string(version_) +
                                   " defines none)");
  }
}

void ContainerReader::Parse() {
  CheckPreamble();
  const std::size_t size = bytes_.size();
  const auto header_bytes = ReadRaw<std::uint64_t>(bytes_, kHeaderLengthAt);
  if (header_bytes > size - kPreambleBytes - kChecksumBytes) {
    Fail(ByteOffset(kHeaderLengthAt), "truncated: the " + std::to_string(header_bytes) +
                                          "-byte JSON header runs past the end of the file (" + std::to_string(size) +
                                          " bytes)");
  }
  data_start_ = kPreambleBytes + header_bytes;
  header_ = json::parse(bytes_.begin() + kPreambleBytes, bytes_.begin() + static_cast<std::ptrdiff_t>(data_start_),
                        nullptr, false);
  const bool parsed = !header_.is_discarded() && header_.is_object();
  // A file cut short fails the checksum too, but saying "truncated" and where helps more.
  if (parsed && header_.contains("data_bytes") && header_["data_bytes"].is_number_unsigned()) {
    const std::uint64_t stated = header_["data_bytes"].get<std::uint64_t>();
    const std::uint64_t expected = data_start_ + stated + kChecksumBytes;
    if (stated > size || size < expected) {
      Fail(ByteOffset(size), "truncated: the header describes " +
                                 (stated > size ? "more than " + std::to_string(size) : std::to_string(expected)) +
                                 " bytes, the file has " + std::to_string(size));
    }
    if (size > expected) {
      Fail(ByteOffset(expected), std::to_string(size - expected) + " unexpected bytes after the checksum");
    }
  }
  const auto stored_crc = ReadRaw<std::uint32_t>(bytes_, size - kChecksumBytes);
  const std::uint32_t crc = Crc32(bytes_.first(size - kChecksumBytes));
  if (stored_crc != crc) {
    char text[96];
    std::snprintf(text, sizeof text, "checksum mismatch (stored %08x, computed %08x): the file is corrupt", stored_crc,
                  crc);
    Fail(ByteOffset(size - kChecksumBytes), text);
  }
  if (!parsed) Fail(ByteOffset(kPreambleBytes), "the JSON header is not a valid JSON object");
  CheckCanonicalHeader(header_bytes);
  data_bytes_ = size - kChecksumBytes - data_start_;
  reads_[&header_].path = "";
  IndexArrays();
}

/// The header must be exactly what the writer prints for it, or re-encoding would change it.
void ContainerReader::CheckCanonicalHeader(std::size_t header_bytes) const {
  const std::string canonical = header_.dump();
  const auto* text = reinterpret_cast<const char*>(bytes_.data() + kPreambleBytes);
  if (canonical.size() == header_bytes && std::memcmp(canonical.data(), text, header_bytes) == 0) return;
  std::size_t at = 0;
  while (at < canonical.size() && at < header_bytes && canonical[at] == text[at]) ++at;
  Fail(ByteOffset(kPreambleBytes + at),
       "the JSON header is not in the form viaface writes (compact, keys sorted, numbers in shortest form), so the "
       "file would not re-encode to the same bytes");
}

void ContainerReader::IndexArrays() {
  HeaderFields root = Header();
  if (root.Get<std::uint64_t>("data_bytes") != data_bytes_) root.Fail("data_bytes", "does not match the file length");
  std::size_t at = 0;  // arrays lie back to back: each starts where the one before ends
  for (const HeaderFields& entry : root.Objects("arrays")) {
    const auto name = entry.Get<std::string>("name");
    const auto dtype = entry.Get<std::string>("dtype");
    const std::size_t element_bytes = DtypeBytes(dtype);
    if (element_bytes == 0) entry.Fail("dtype", "'" + dtype + "' is not one of f64, f32, u32, u16, u8");
    const auto order_name = entry.Get<std::string>("order");
    if (order_name != "column-major" && order_name != "row-major") {
      entry.Fail("order", "'" + order_name + "' is neither column-major nor row-major");
    }
    const auto shape = entry.Get<std::vector<std::uint64_t>>("shape");
    // The size the shape implies, checked against the array section before anyone allocates it.
    std::uint64_t needed = element_bytes;
    bool fits = true;
    if (std::find(shape.begin(), shape.end(), 0) != shape.end()) {
      needed = 0;
    } else {
      for (std::uint64_t s : shape) {
        fits = fits && needed <= data_bytes_ / s;
        if (fits) needed *= s;
      }
    }
    const std::string place = "array '" + name + "'";
    if (!fits || needed > data_bytes_) {
      double claimed = static_cast<double>(element_bytes);
      for (std::uint64_t s : shape) claimed *= static_cast<double>(s);
      char text[64];
      std::snprintf(text, sizeof text, "%.4g", claimed);
      Fail(place, "its shape " + ShapeText(shape) + " of " + dtype + " needs " + text +
                      " bytes, more than the whole array section (" + std::to_string(data_bytes_) + " bytes)");
    }
    const auto bytes = entry.Get<std::uint64_t>("bytes");
    if (bytes != needed) {
      entry.Fail("bytes", "is " + std::to_string(bytes) + ", but shape " + ShapeText(shape) + " of " + dtype +
                              " takes " + std::to_string(needed));
    }
    const auto offset = entry.Get<std::uint64_t>("offset");
    if (offset != at) {
      entry.Fail("offset", "is " + std::to_string(offset) + ", expected " + std::to_string(at) +
                               ": the arrays lie back to back in the order of the list");
    }
    if (bytes > data_bytes_ - at) Fail(place, "runs past the end of the array section");
    const ArrayOrder order = order_name == "column-major" ? ArrayOrder::kColumnMajor : ArrayOrder::kRowMajor;
    if (!arrays_.emplace(name, Array{dtype, shape, order, at, bytes}).second) {
      entry.Fail("name", "array '" + name + "' appears twice");
    }
    array_order_.push_back(name);
    at += bytes;
  }
  if (at != data_bytes_) {
    root.Fail("data_bytes", "is " + std::to_string(data_bytes_) + ", but the arrays hold " + std::to_string(at) +
                                " bytes");
  }
}

const ContainerReader::Array& ContainerReader::Find(std::string_view name) const {
  const auto it = arrays_.find(name);
  if (it == arrays_.end()) Fail("header field 'arrays'", "array '" + std::string(name) + "' is missing");
  return it->second;
}

std::vector<std::uint64_t> ContainerReader::ArrayShape(std::string_view name) const { return Find(name).shape; }

std::span<const std::uint8_t> ContainerReader::ArrayBytes(std::string_view name, std::string_view dtype,
                                                          const std::vector<std::int64_t>& shape, ArrayOrder order) {
  const Array& a = Find(name);
  const std::string place = "array '" + std::string(name) + "'";
  if (a.dtype != dtype) Fail(place, "has dtype '" + a.dtype + "', expected '" + std::string(dtype) + "'");
  const bool same_shape = shape.size() == a.shape.size() &&
                          std::equal(shape.begin(), shape.end(), a.shape.begin(), [](std::int64_t e, std::uint64_t s) {
                            return e >= 0 && static_cast<std::uint64_t>(e) == s;
                          });
  if (!same_shape) Fail(place, "has shape " + ShapeText(a.shape) + ", expected " + ShapeText(shape));
  if (a.order != order) Fail(place, std::string("is ") + OrderName(a.order) + ", expected " + OrderName(order));
  arrays_read_.emplace(name);
  return bytes_.subspan(data_start_ + a.offset, a.bytes);
}

Eigen::MatrixXd ContainerReader::ReadMatrix(std::string_view name, std::int64_t rows, std::int64_t cols) {
  const std::span<const std::uint8_t> bytes = ArrayBytes(name, "f64", {rows, cols}, ArrayOrder::kColumnMajor);
  Eigen::MatrixXd m(rows, cols);
  if (!bytes.empty()) std::memcpy(m.data(), bytes.data(), bytes.size());
  return m;
}

Eigen::VectorXd ContainerReader::ReadVector(std::string_view name, std::int64_t size) {
  const std::span<const std::uint8_t> bytes = ArrayBytes(name, "f64", {size}, ArrayOrder::kColumnMajor);
  Eigen::VectorXd v(size);
  if (!bytes.empty()) std::memcpy(v.data(), bytes.data(), bytes.size());
  return v;
}

void ContainerReader::Finish() const {
  const std::string of = "is not a field of a format-" + std::to_string(version_) + " " + std::string(kind_.what);
  std::vector<std::string> unread;
  for (const auto& [object, reads] : reads_) {
    for (const auto& item : object->items()) {
      if (!reads.keys.contains(item.key())) unread.push_back(reads.path.empty() ? item.key() : reads.path + "." + item.key());
    }
  }
  if (!unread.empty()) Fail("header field '" + *std::min_element(unread.begin(), unread.end()) + "'", of);
  for (const std::string& name : array_order_) {
    if (!arrays_read_.contains(name)) {
      Fail("array '" + name + "'", "is not an array of a format-" + std::to_string(version_) + " " +
                                       std::string(kind_.what));
    }
  }
}

}  // namespace viaface::base
