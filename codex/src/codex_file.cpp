// The .codex file (docs/codex.md): magic, version, size, five length-prefixed sections
// (phones, channels, provenance, utterances, head motion), CRC-32; and the JSON dump.
#include "viaface/codex/codex_file.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "viaface/base/atomic_output_file.h"
#include "viaface/base/checksum.h"
#include "viaface/base/error.h"
#include "viaface/base/utf8.h"
#include "viaface/codex/phone_classes.h"

namespace viaface::codex {

namespace {

// 0x89 first, as PNG and .vpt do, would break the readable magic the brief asks for; the
// version and size fields right after it catch a text-mode transfer just as well (any CR/LF
// mangling changes the size or the CRC).
constexpr char kMagic[8] = {'V', 'I', 'A', 'F', 'C', 'O', 'D', 'X'};
constexpr std::size_t kHeaderBytes = 8 + 4 + 8;  // magic, version, file size
constexpr std::size_t kCrcBytes = 4;
constexpr std::size_t kSectionHeaderBytes = 8;  // tag, length
constexpr char kSectionTags[5][5] = {"PHON", "CHAN", "PROV", "UTTS", "HEAD"};

// ---------------------------------------------------------------------------------------------
// Writing (little-endian)

class Writer {
 public:
  std::vector<std::uint8_t> bytes;

  void U8(std::uint8_t v) { bytes.push_back(v); }
  void U16(std::uint16_t v) {
    for (int i = 0; i < 2; ++i) bytes.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void U32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) bytes.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void U64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) bytes.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void F32(float v) { U32(std::bit_cast<std::uint32_t>(v)); }
  void F64(double v) { U64(std::bit_cast<std::uint64_t>(v)); }
  void Count(std::size_t n, const char* what) {
    if (n > std::numeric_limits<std::uint32_t>::max()) {
      throw std::invalid_argument(std::string("EncodeCodex: too many ") + what + " for a u32 count");
    }
    U32(static_cast<std::uint32_t>(n));
  }
  void String(const std::string& s) {
    Count(s.size(), "bytes in a string");
    bytes.insert(bytes.end(), s.begin(), s.end());
  }
  void Strings(const std::vector<std::string>& list) {
    Count(list.size(), "strings");
    for (const std::string& s : list) String(s);
  }
  void VectorF64(const Eigen::VectorXd& v) {
    Count(static_cast<std::size_t>(v.size()), "values");
    for (Eigen::Index i = 0; i < v.size(); ++i) F64(v[i]);
  }
  /// u32 rows, u32 cols, then the values row by row; an empty matrix as 0 × 0.
  void MatrixF64(const Eigen::MatrixXd& m) {
    Count(static_cast<std::size_t>(m.size() == 0 ? 0 : m.rows()), "rows");
    Count(static_cast<std::size_t>(m.size() == 0 ? 0 : m.cols()), "columns");
    for (Eigen::Index r = 0; r < m.rows(); ++r) {
      for (Eigen::Index c = 0; c < m.cols(); ++c) F64(m(r, c));
    }
  }
  /// Starts a section: its tag and a length to fill in by EndSection.
  std::size_t BeginSection(const char* tag) {
    bytes.insert(bytes.end(), tag, tag + 4);
    U32(0);
    return bytes.size();
  }
  void EndSection(std::size_t body_start) {
    const std::size_t length = bytes.size() - body_start;
    if (length > std::numeric_limits<std::uint32_t>::max())
      throw std::invalid_argument("EncodeCodex: a section over 4 GiB");
    for (int i = 0; i < 4; ++i) bytes[body_start - 4 + i] = static_cast<std::uint8_t>(length >> (8 * i));
  }
};

float ToF32(double v, const char* what) {
  const auto f = static_cast<float>(v);
  if (!std::isfinite(f)) throw std::invalid_argument(std::string("EncodeCodex: ") + what + " does not fit a float32");
  return f;
}

// ---------------------------------------------------------------------------------------------
// Reading, every problem an InputError at a byte offset

[[noreturn]] void Fail(const std::string& name, std::size_t at, const std::string& cause) {
  throw InputError(name, "byte " + std::to_string(at), cause);
}

class Reader {
 public:
  /// Reads bytes [begin, end) of the file; offsets in messages are file offsets.
  Reader(std::span<const std::uint8_t> file, std::size_t begin, std::size_t end, const std::string& name)
      : file_(file), at_(begin), end_(end), name_(name) {}

  [[noreturn]] void Fail(std::size_t at, const std::string& cause) const { codex::Fail(name_, at, cause); }
  std::size_t at() const { return at_; }
  std::size_t left() const { return end_ - at_; }

  void Need(std::size_t n, const char* what) const {
    if (n > left()) {
      Fail(at_, std::string(what) + " needs " + std::to_string(n) + " bytes but only " + std::to_string(left()) +
                    " are left in its section");
    }
  }
  std::uint64_t Unsigned(int n, const char* what) {
    Need(static_cast<std::size_t>(n), what);
    std::uint64_t v = 0;
    for (int i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(file_[at_ + i]) << (8 * i);
    at_ += static_cast<std::size_t>(n);
    return v;
  }
  std::uint8_t U8(const char* what) { return static_cast<std::uint8_t>(Unsigned(1, what)); }
  std::uint16_t U16(const char* what) { return static_cast<std::uint16_t>(Unsigned(2, what)); }
  std::uint32_t U32(const char* what) { return static_cast<std::uint32_t>(Unsigned(4, what)); }
  std::uint64_t U64(const char* what) { return Unsigned(8, what); }
  float F32(const char* what) {
    const std::size_t start = at_;
    const float v = std::bit_cast<float>(U32(what));
    if (!std::isfinite(v)) Fail(start, std::string(what) + " is not a finite number");
    return v;
  }
  /// A float32 offset from a float64 origin, as the encoder writes it: the time origin + offset,
  /// which must give back the same offset bits (so that re-encoding reproduces the file).
  double Time(double origin, const char* what) {
    const std::size_t start = at_;
    const float offset = F32(what);
    const double t = origin + static_cast<double>(offset);
    if (std::bit_cast<std::uint32_t>(static_cast<float>(t - origin)) != std::bit_cast<std::uint32_t>(offset)) {
      Fail(start, std::string(what) + " " + std::to_string(offset) + " s is finer than its origin " +
                      std::to_string(origin) + " s can hold");
    }
    return t;
  }
  double F64(const char* what) {
    const std::size_t start = at_;
    const double v = std::bit_cast<double>(U64(what));
    if (!std::isfinite(v)) Fail(start, std::string(what) + " is not a finite number");
    return v;
  }
  /// A u32 count of items of at least item_bytes each, checked against the bytes left before
  /// anything is allocated for them.
  std::size_t Count(std::size_t item_bytes, const char* what) {
    const std::size_t start = at_;
    const std::uint64_t n = U32(what);
    if (item_bytes > 0 && n > left() / item_bytes) {
      Fail(start, std::string(what) + " " + std::to_string(n) + " needs at least " + std::to_string(n * item_bytes) +
                      " bytes but only " + std::to_string(left()) + " are left in its section");
    }
    return static_cast<std::size_t>(n);
  }
  std::string String(const char* what) {
    const std::size_t start = at_;
    const std::size_t n = Count(1, what);
    std::string s(reinterpret_cast<const char*>(file_.data() + at_), n);
    if (!base::IsValidUtf8(s)) Fail(start, std::string(what) + " is not valid UTF-8");
    at_ += n;
    return s;
  }
  std::vector<std::string> Strings(const char* what) {
    const std::size_t n = Count(4, what);
    std::vector<std::string> list;
    list.reserve(n);
    for (std::size_t i = 0; i < n; ++i) list.push_back(String(what));
    return list;
  }
  Eigen::VectorXd VectorF64(const char* what) {
    const std::size_t n = Count(8, what);
    Eigen::VectorXd v(static_cast<Eigen::Index>(n));
    for (std::size_t i = 0; i < n; ++i) v[static_cast<Eigen::Index>(i)] = F64(what);
    return v;
  }
  Eigen::MatrixXd MatrixF64(const char* what) {
    const std::size_t start = at_;
    const std::uint64_t rows = U32(what), cols = U32(what);
    // Empty is 0 × 0 only: a 4·10⁹ × 0 matrix would hold nothing yet cost a loop over its rows.
    if ((rows == 0) != (cols == 0)) {
      Fail(start, std::string(what) + " is " + std::to_string(rows) + " x " + std::to_string(cols) +
                      ": an empty matrix must be 0 x 0");
    }
    if (cols != 0 && rows > left() / 8 / cols) {
      Fail(start, std::string(what) + " of " + std::to_string(rows) + " x " + std::to_string(cols) +
                      " needs more bytes than the " + std::to_string(left()) + " left in its section");
    }
    Eigen::MatrixXd m(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
    for (Eigen::Index r = 0; r < m.rows(); ++r) {
      for (Eigen::Index c = 0; c < m.cols(); ++c) m(r, c) = F64(what);
    }
    return m;
  }

 private:
  std::span<const std::uint8_t> file_;
  std::size_t at_, end_;
  const std::string& name_;
};

// ---------------------------------------------------------------------------------------------
// Sections

void WritePhones(Writer& w, const CodexContents& c) { w.Strings(c.phones); }

void WriteChannels(Writer& w, const CodexChannels& ch) {
  w.U8(ch.basis == ChannelBasis::kMarkers ? 0 : 1);
  w.String(ch.model_name);
  w.String(ch.model_fingerprint);
  w.Strings(ch.channel_names);
  w.Strings(ch.marker_names);
  w.MatrixF64(ch.output_map);
  w.VectorF64(ch.output_offset);
  w.VectorF64(ch.neutral_markers);
  w.F64(ch.rate_hz);
  w.F64(ch.error_bound_mm);
}

void WriteProvenance(Writer& w, const CodexProvenance& p) {
  w.String(p.corpus_kind);
  w.String(p.corpus_generator);
  w.String(p.corpus_version);
  w.U8(p.corpus_seed ? 1 : 0);
  w.U64(p.corpus_seed.value_or(0));
  w.String(p.corpus_source);
  w.String(p.speaker);
  w.String(p.language);
  w.String(p.builder);
  w.String(p.build_options);
}

/// Times are float32 offsets from the utterance's origin (its first phone's start, float64),
/// so their precision is that of the utterance's length, not of its place in the recording.
void WriteUtterances(Writer& w, const CodexContents& c) {
  if (c.phones.size() > 0xFFFF) throw std::invalid_argument("EncodeCodex: more than 65535 phones");
  w.Count(c.utterances.size(), "utterances");
  for (const CodexUtterance& u : c.utterances) {
    w.String(u.id);
    w.String(u.text);
    const double origin = u.phones.front().start_s;
    w.F64(origin);
    w.Count(u.phones.size(), "phones");
    for (const CodexPhone& p : u.phones) {
      w.U16(static_cast<std::uint16_t>(p.phone));
      w.F32(ToF32(p.end_s - origin, "a phone end"));
    }
    const int n = u.via.via_point_count();
    w.Count(static_cast<std::size_t>(n), "via points");
    float previous = -std::numeric_limits<float>::infinity();
    for (int i = 0; i < n; ++i) {
      const float t = ToF32(u.via.times[i] - origin, "a via-point time");
      if (!(t > previous)) {
        throw std::invalid_argument("EncodeCodex: utterance " + u.id + ": via points " + std::to_string(i) + " and " +
                                    std::to_string(i + 1) + " round to the same float32 time");
      }
      previous = t;
      w.F32(t);
    }
    for (int i = 0; i < n; ++i) {
      for (Eigen::Index ch = 0; ch < u.via.positions.cols(); ++ch)
        w.F32(ToF32(u.via.positions(i, ch), "a via-point position"));
    }
  }
}

void WriteHeadMotion(Writer& w, const CodexHeadMotion& h) {
  w.F64(h.rate_hz);
  w.Count(static_cast<std::size_t>(h.pose.rows()), "head-motion frames");
  for (Eigen::Index f = 0; f < h.pose.rows(); ++f) {
    for (Eigen::Index k = 0; k < 6; ++k) w.F32(ToF32(h.pose(f, k), "a head pose value"));
  }
}

std::vector<std::string> ReadPhones(Reader& r) { return r.Strings("phone count"); }

CodexChannels ReadChannels(Reader& r) {
  CodexChannels ch;
  const std::size_t at = r.at();
  const std::uint8_t basis = r.U8("channel basis");
  if (basis > 1) r.Fail(at, "channel basis " + std::to_string(basis) + " is neither 0 (markers) nor 1 (coefficients)");
  ch.basis = basis == 0 ? ChannelBasis::kMarkers : ChannelBasis::kFaceCoefficients;
  ch.model_name = r.String("model name");
  ch.model_fingerprint = r.String("model fingerprint");
  ch.channel_names = r.Strings("channel count");
  ch.marker_names = r.Strings("marker count");
  ch.output_map = r.MatrixF64("output map");
  ch.output_offset = r.VectorF64("output offset");
  ch.neutral_markers = r.VectorF64("neutral markers");
  ch.rate_hz = r.F64("via-point rate");
  ch.error_bound_mm = r.F64("error bound");
  return ch;
}

CodexProvenance ReadProvenance(Reader& r) {
  CodexProvenance p;
  p.corpus_kind = r.String("corpus kind");
  p.corpus_generator = r.String("corpus generator");
  p.corpus_version = r.String("corpus version");
  const std::size_t at = r.at();
  const std::uint8_t has_seed = r.U8("seed flag");
  if (has_seed > 1) r.Fail(at, "seed flag " + std::to_string(has_seed) + " is neither 0 nor 1");
  const std::size_t seed_at = r.at();
  const std::uint64_t seed = r.U64("corpus seed");
  if (has_seed) {
    p.corpus_seed = seed;
  } else if (seed != 0) {
    r.Fail(seed_at, "a corpus seed of " + std::to_string(seed) + " with the seed flag 0 (no seed) must be 0");
  }
  p.corpus_source = r.String("corpus source");
  p.speaker = r.String("speaker");
  p.language = r.String("language");
  p.builder = r.String("builder");
  p.build_options = r.String("build options");
  return p;
}

std::vector<CodexUtterance> ReadUtterances(Reader& r, std::size_t phone_count, std::size_t channel_count) {
  // An utterance takes at least: id, text (4 + 4), origin 8, phone count 4, via count 4.
  const std::size_t n = r.Count(24, "utterance count");
  std::vector<CodexUtterance> utterances(n);
  for (std::size_t k = 0; k < n; ++k) {
    CodexUtterance& u = utterances[k];
    u.id = r.String("utterance id");
    u.text = r.String("utterance text");
    const double origin = r.F64("utterance origin");
    const std::size_t phones = r.Count(6, "phone count");
    u.phones.resize(phones);
    double start = origin;
    for (std::size_t i = 0; i < phones; ++i) {
      const std::size_t at = r.at();
      const std::uint16_t index = r.U16("phone index");
      if (index >= phone_count) {
        r.Fail(at, "utterance " + u.id + ": phone index " + std::to_string(index) + " is outside the phone set of " +
                       std::to_string(phone_count));
      }
      const double end = r.Time(origin, "phone end");
      u.phones[i] = {index, start, end};
      start = end;
    }
    // Each via point: a time and channel_count positions, 4 bytes each.
    const std::size_t via = r.Count(4 * (channel_count + 1), "via-point count");
    u.via.times.resize(via);
    for (std::size_t i = 0; i < via; ++i) u.via.times[i] = r.Time(origin, "via-point time");
    u.via.positions.resize(static_cast<Eigen::Index>(via), static_cast<Eigen::Index>(channel_count));
    for (Eigen::Index i = 0; i < u.via.positions.rows(); ++i) {
      for (Eigen::Index c = 0; c < u.via.positions.cols(); ++c) u.via.positions(i, c) = r.F32("via-point position");
    }
  }
  return utterances;
}

CodexHeadMotion ReadHeadMotion(Reader& r) {
  CodexHeadMotion h;
  h.rate_hz = r.F64("head-motion rate");
  const std::size_t frames = r.Count(6 * 4, "head-motion frame count");
  h.pose.resize(static_cast<Eigen::Index>(frames), frames == 0 ? 0 : 6);
  for (Eigen::Index f = 0; f < h.pose.rows(); ++f) {
    for (Eigen::Index k = 0; k < 6; ++k) h.pose(f, k) = r.F32("head pose value");
  }
  return h;
}

nlohmann::json ToJson(const Eigen::MatrixXd& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(std::move(row));
  }
  return rows;
}
nlohmann::json ToJson(const Eigen::VectorXd& v) {
  nlohmann::json list = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) list.push_back(v[i]);
  return list;
}
nlohmann::json ToJson(const ViaPointArrays& via, const char* time_key) {
  return {{time_key, via.times}, {"positions", ToJson(via.positions)}};
}

}  // namespace

std::vector<std::uint8_t> EncodeCodex(const Codex& codex) {
  const CodexContents& c = codex.contents();
  Writer w;
  w.bytes.insert(w.bytes.end(), kMagic, kMagic + 8);
  w.U32(kCodexFileVersion);
  w.U64(0);  // the file size, filled in below
  std::size_t body = w.BeginSection(kSectionTags[0]);
  WritePhones(w, c);
  w.EndSection(body);
  body = w.BeginSection(kSectionTags[1]);
  WriteChannels(w, c.channels);
  w.EndSection(body);
  body = w.BeginSection(kSectionTags[2]);
  WriteProvenance(w, c.provenance);
  w.EndSection(body);
  body = w.BeginSection(kSectionTags[3]);
  WriteUtterances(w, c);
  w.EndSection(body);
  body = w.BeginSection(kSectionTags[4]);
  WriteHeadMotion(w, c.head_motion);
  w.EndSection(body);
  const std::uint64_t size = w.bytes.size() + kCrcBytes;
  for (int i = 0; i < 8; ++i) w.bytes[12 + i] = static_cast<std::uint8_t>(size >> (8 * i));
  w.U32(base::Crc32(w.bytes));
  return std::move(w.bytes);
}

Codex DecodeCodex(std::span<const std::uint8_t> bytes, const std::string& name) {
  auto fail = [&](std::size_t at, const std::string& cause) { Fail(name, at, cause); };
  const std::size_t magic_bytes = std::min<std::size_t>(bytes.size(), 8);
  if (magic_bytes > 0 && std::memcmp(bytes.data(), kMagic, magic_bytes) != 0)
    fail(0, "not a codex file (no VIAFCODX magic)");
  if (bytes.size() < kHeaderBytes + kCrcBytes) {
    fail(bytes.size(), "truncated: a codex file has at least " + std::to_string(kHeaderBytes + kCrcBytes) +
                           " bytes, this one " + std::to_string(bytes.size()));
  }
  Reader header(bytes, 8, kHeaderBytes, name);
  const std::uint32_t version = header.U32("format version");
  if (version == 0) fail(8, "format version 0 does not exist");
  if (version > static_cast<std::uint32_t>(kCodexFileVersion)) {
    fail(8, "format version " + std::to_string(version) + " is newer than this reader (version " +
                std::to_string(kCodexFileVersion) + "); update viaface");
  }
  const std::uint64_t size = header.U64("file size");
  if (size != bytes.size()) {
    fail(12, (size > bytes.size() ? "truncated: the header says " : "the header says ") + std::to_string(size) +
                 " bytes, the file has " + std::to_string(bytes.size()));
  }
  const std::size_t crc_at = bytes.size() - kCrcBytes;
  Reader trailer(bytes, crc_at, bytes.size(), name);
  const std::uint32_t stored = trailer.U32("CRC-32");
  const std::uint32_t computed = base::Crc32(bytes.first(crc_at));
  if (stored != computed) {
    char cause[96];
    std::snprintf(cause, sizeof cause, "CRC-32 mismatch (stored %08X, computed %08X): the file is corrupt", stored,
                  computed);
    fail(crc_at, cause);
  }

  CodexContents contents;
  std::size_t at = kHeaderBytes;
  for (int s = 0; s < 5; ++s) {
    const char* tag = kSectionTags[s];
    if (crc_at - at < kSectionHeaderBytes) fail(at, std::string("truncated: section ") + tag + " is missing");
    if (std::memcmp(bytes.data() + at, tag, 4) != 0) fail(at, std::string("expected section ") + tag);
    Reader length_reader(bytes, at + 4, at + 8, name);
    const std::uint32_t length = length_reader.U32("section length");
    const std::size_t body = at + kSectionHeaderBytes;
    if (length > crc_at - body) {
      fail(at + 4, std::string("section ") + tag + " claims " + std::to_string(length) + " bytes, only " +
                       std::to_string(crc_at - body) + " are left before the CRC");
    }
    Reader r(bytes, body, body + length, name);
    switch (s) {
      case 0: contents.phones = ReadPhones(r); break;
      case 1: contents.channels = ReadChannels(r); break;
      case 2: contents.provenance = ReadProvenance(r); break;
      case 3:
        contents.utterances = ReadUtterances(r, contents.phones.size(), contents.channels.channel_names.size());
        break;
      case 4: contents.head_motion = ReadHeadMotion(r); break;
    }
    if (r.left() != 0)
      fail(r.at(), std::string("section ") + tag + " has " + std::to_string(r.left()) + " bytes left over");
    at = body + length;
  }
  if (at != crc_at) fail(at, std::to_string(crc_at - at) + " unexpected bytes before the CRC");
  return Codex::FromContents(std::move(contents), name);
}

void WriteCodexFile(const std::filesystem::path& path, const Codex& codex) {
  const std::vector<std::uint8_t> bytes = EncodeCodex(codex);
  base::AtomicOutputFile out(path);
  {
    std::ofstream stream(out.temp_path(), std::ios::binary);
    if (!stream) throw InputError(path.string(), "", "cannot create the file");
    stream.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    stream.close();
    if (!stream) throw InputError(path.string(), "", "writing failed (disk full?)");
  }
  out.Commit();
}

Codex ReadCodexFile(const std::filesystem::path& path) {
  std::ifstream stream(path, std::ios::binary);
  if (!stream) throw InputError(path.string(), "", "cannot open the codex file");
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(stream)), std::istreambuf_iterator<char>());
  if (stream.bad()) throw InputError(path.string(), "", "reading failed");
  return DecodeCodex(bytes, path.string());
}

std::string CodexToJson(const Codex& codex, bool tokens) {
  using nlohmann::json;
  const CodexContents& c = codex.contents();
  const CodexProvenance& p = c.provenance;
  const CodexChannels& ch = c.channels;
  json out;
  out["format"] = "viaface codex";
  out["version"] = kCodexFileVersion;
  out["provenance"] = {{"corpus_kind", p.corpus_kind},
                       {"corpus_generator", p.corpus_generator},
                       {"corpus_version", p.corpus_version},
                       {"corpus_seed", p.corpus_seed ? json(*p.corpus_seed) : json(nullptr)},
                       {"corpus_source", p.corpus_source},
                       {"speaker", p.speaker},
                       {"language", p.language},
                       {"builder", p.builder},
                       {"build_options", p.build_options}};
  out["channels"] = {{"basis", std::string(ToString(ch.basis))},
                     {"model_name", ch.model_name},
                     {"model_fingerprint", ch.model_fingerprint},
                     {"channel_names", ch.channel_names},
                     {"marker_names", ch.marker_names},
                     {"output_map", ToJson(ch.output_map)},
                     {"output_offset", ToJson(ch.output_offset)},
                     {"neutral_markers", ToJson(ch.neutral_markers)},
                     {"rate_hz", ch.rate_hz},
                     {"error_bound_mm", ch.error_bound_mm}};
  std::size_t via_points = 0;
  for (const CodexUtterance& u : c.utterances) via_points += static_cast<std::size_t>(u.via.via_point_count());
  out["counts"] = {{"phones", c.phones.size()},
                   {"utterances", c.utterances.size()},
                   {"triphones", codex.triphone_count()},
                   {"tokens", codex.tokens().size()},
                   {"via_points", via_points}};
  json phones = json::array();
  for (std::size_t i = 0; i < c.phones.size(); ++i) {
    const PhoneDurationStats& s = codex.durations()[i];
    phones.push_back({{"phone", c.phones[i]},
                      {"class", VisemeClass(c.phones[i], p.language)},
                      {"tokens", s.count},
                      {"mean_s", s.mean_s},
                      {"sd_s", s.sd_s},
                      {"min_s", s.min_s},
                      {"max_s", s.max_s}});
  }
  out["phones"] = std::move(phones);
  json utterances = json::array();
  for (const CodexUtterance& u : c.utterances) {
    json labels = json::array();
    for (const CodexPhone& ph : u.phones)
      labels.push_back({{"phone", c.phones[ph.phone]}, {"start_s", ph.start_s}, {"end_s", ph.end_s}});
    utterances.push_back(
        {{"id", u.id}, {"text", u.text}, {"phones", std::move(labels)}, {"via_points", ToJson(u.via, "times_s")}});
  }
  out["utterances"] = std::move(utterances);
  out["head_motion"] = {
      {"rate_hz", c.head_motion.rate_hz}, {"frames", c.head_motion.pose.rows()}, {"pose", ToJson(c.head_motion.pose)}};
  if (tokens) {
    auto name = [&](int phone) { return phone < 0 ? std::string(kEdgePhone) : c.phones[phone]; };
    json list = json::array();
    for (const CodexToken& t : codex.tokens()) {
      const TriphoneKey key = codex.KeyOf(t);
      const Eigen::Vector3d d = codex.TokenPhoneDurations(t);
      list.push_back({{"utterance", c.utterances[t.utterance].id},
                      {"phone_index", t.phone},
                      {"triphone", {name(key.left), name(key.centre), name(key.right)}},
                      {"durations_s", {d[0], d[1], d[2]}},
                      {"start_s", c.utterances[t.utterance].phones[t.phone].start_s},
                      {"via_points", ToJson(codex.NormalisedTokenViaPoints(t), "u")}});
    }
    out["tokens"] = std::move(list);
  }
  // Invalid UTF-8 (a corpus text in another encoding) is replaced rather than refused.
  return out.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

}  // namespace viaface::codex
