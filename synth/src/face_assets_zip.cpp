// Reading one member out of a zip archive in memory: the central directory (PKWARE APPNOTE
// 4.3.12–4.3.16) and a small raw-DEFLATE decoder (RFC 1951; structured after Mark Adler's
// puff.c). Only what the TalkingHead targets zip needs: stored or deflated members, no zip64.
#include <array>
#include <cstdint>
#include <string>

#include "viaface/codex/crc32.h"
#include "viaface/corpus/error.h"
#include "viaface/synth/face_assets.h"

namespace viaface::synth {

namespace {

struct InflateError {
  const char* cause;
};

class Inflater {
 public:
  Inflater(const std::uint8_t* data, std::size_t size) : in_(data), size_(size) {}

  std::string Run(std::size_t expected_size) {
    out_.reserve(expected_size);
    int last = 0;
    do {
      last = Bits(1);
      const int type = Bits(2);
      if (type == 0) Stored();
      else if (type == 1) Fixed();
      else if (type == 2) Dynamic();
      else throw InflateError{"invalid block type"};
    } while (!last);
    return std::move(out_);
  }

 private:
  static constexpr int kMaxBits = 15;
  struct Huffman {
    std::array<short, kMaxBits + 1> count{};
    std::array<short, 288> symbol{};
  };

  int Bits(int need) {
    long value = bit_buffer_;
    while (bit_count_ < need) {
      if (pos_ >= size_) throw InflateError{"compressed data ends early"};
      value |= static_cast<long>(in_[pos_++]) << bit_count_;
      bit_count_ += 8;
    }
    bit_buffer_ = static_cast<int>(value >> need);
    bit_count_ -= need;
    return static_cast<int>(value & ((1L << need) - 1));
  }

  void Stored() {
    bit_buffer_ = 0;
    bit_count_ = 0;
    if (pos_ + 4 > size_) throw InflateError{"stored block header cut short"};
    const unsigned len = in_[pos_] | (in_[pos_ + 1] << 8);
    const unsigned nlen = in_[pos_ + 2] | (in_[pos_ + 3] << 8);
    pos_ += 4;
    if (len != (~nlen & 0xffffu)) throw InflateError{"stored block length check failed"};
    if (pos_ + len > size_) throw InflateError{"stored block cut short"};
    out_.append(reinterpret_cast<const char*>(in_ + pos_), len);
    pos_ += len;
  }

  int Decode(const Huffman& h) {
    int code = 0, first = 0, index = 0;
    for (int len = 1; len <= kMaxBits; ++len) {
      code |= Bits(1);
      const int count = h.count[len];
      if (code - count < first) return h.symbol[index + (code - first)];
      index += count;
      first += count;
      first <<= 1;
      code <<= 1;
    }
    throw InflateError{"invalid Huffman code"};
  }

  // Canonical Huffman table from code lengths; returns < 0 if over-subscribed.
  static int Construct(Huffman& h, const short* length, int n) {
    h.count.fill(0);
    for (int s = 0; s < n; ++s) h.count[length[s]]++;
    if (h.count[0] == n) return 0;
    int left = 1;
    for (int len = 1; len <= kMaxBits; ++len) {
      left <<= 1;
      left -= h.count[len];
      if (left < 0) return left;
    }
    std::array<short, kMaxBits + 1> offs{};
    for (int len = 1; len < kMaxBits; ++len) offs[len + 1] = offs[len] + h.count[len];
    for (int s = 0; s < n; ++s)
      if (length[s] != 0) h.symbol[offs[length[s]]++] = static_cast<short>(s);
    return left;
  }

  void Codes(const Huffman& lencode, const Huffman& distcode) {
    static constexpr short kLenBase[29] = {3, 4, 5, 6, 7, 8, 9, 10, 11, 13, 15, 17, 19, 23, 27, 31,
                                           35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258};
    static constexpr short kLenExtra[29] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
    static constexpr short kDistBase[30] = {1, 2, 3, 4, 5, 7, 9, 13, 17, 25, 33, 49, 65, 97, 129,
                                            193, 257, 385, 513, 769, 1025, 1537, 2049, 3073, 4097,
                                            6145, 8193, 12289, 16385, 24577};
    static constexpr short kDistExtra[30] = {0, 0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6, 7, 7, 8, 8, 9, 9, 10, 10, 11, 11, 12, 12, 13, 13};
    while (true) {
      int symbol = Decode(lencode);
      if (symbol < 256) {
        out_ += static_cast<char>(symbol);
      } else if (symbol == 256) {
        return;
      } else {
        symbol -= 257;
        if (symbol >= 29) throw InflateError{"invalid length symbol"};
        const int len = kLenBase[symbol] + Bits(kLenExtra[symbol]);
        const int dsym = Decode(distcode);
        if (dsym >= 30) throw InflateError{"invalid distance symbol"};
        const std::size_t dist = static_cast<std::size_t>(kDistBase[dsym] + Bits(kDistExtra[dsym]));
        if (dist > out_.size()) throw InflateError{"distance too far back"};
        for (int i = 0; i < len; ++i) out_ += out_[out_.size() - dist];
      }
    }
  }

  void Fixed() {
    static const auto tables = [] {
      std::pair<Huffman, Huffman> t;
      short lengths[288];
      int s = 0;
      for (; s < 144; ++s) lengths[s] = 8;
      for (; s < 256; ++s) lengths[s] = 9;
      for (; s < 280; ++s) lengths[s] = 7;
      for (; s < 288; ++s) lengths[s] = 8;
      Construct(t.first, lengths, 288);
      for (s = 0; s < 30; ++s) lengths[s] = 5;
      Construct(t.second, lengths, 30);
      return t;
    }();
    Codes(tables.first, tables.second);
  }

  void Dynamic() {
    static constexpr short kOrder[19] = {16, 17, 18, 0, 8, 7, 9, 6, 10, 5, 11, 4, 12, 3, 13, 2, 14, 1, 15};
    const int nlen = Bits(5) + 257, ndist = Bits(5) + 1, ncode = Bits(4) + 4;
    if (nlen > 286 || ndist > 30) throw InflateError{"bad dynamic block counts"};
    short lengths[320] = {};
    for (int i = 0; i < ncode; ++i) lengths[kOrder[i]] = static_cast<short>(Bits(3));
    Huffman lencode, distcode;
    if (Construct(lencode, lengths, 19) != 0) throw InflateError{"incomplete code-length code"};
    int index = 0;
    while (index < nlen + ndist) {
      int symbol = Decode(lencode);
      if (symbol < 16) {
        lengths[index++] = static_cast<short>(symbol);
      } else {
        short len = 0;
        int repeat;
        if (symbol == 16) {
          if (index == 0) throw InflateError{"repeat with no previous length"};
          len = lengths[index - 1];
          repeat = 3 + Bits(2);
        } else if (symbol == 17) {
          repeat = 3 + Bits(3);
        } else {
          repeat = 11 + Bits(7);
        }
        if (index + repeat > nlen + ndist) throw InflateError{"too many lengths"};
        while (repeat--) lengths[index++] = len;
      }
    }
    if (lengths[256] == 0) throw InflateError{"no end-of-block code"};
    const int err = Construct(lencode, lengths, nlen);
    if (err < 0 || (err > 0 && nlen - lencode.count[0] != 1)) throw InflateError{"bad literal/length code"};
    const int derr = Construct(distcode, lengths + nlen, ndist);
    if (derr < 0 || (derr > 0 && ndist - distcode.count[0] != 1)) throw InflateError{"bad distance code"};
    Codes(lencode, distcode);
  }

  const std::uint8_t* in_;
  std::size_t size_;
  std::size_t pos_ = 0;
  int bit_buffer_ = 0, bit_count_ = 0;
  std::string out_;
};

// CRC-32 (ISO 3309, reflected polynomial 0xEDB88320), as zip stores it per member.
std::uint32_t Crc32(const std::string& bytes) {
  return codex::Crc32({reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()});
}

std::uint32_t Le(const std::string& b, std::size_t at, int bytes) {
  std::uint32_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | static_cast<std::uint8_t>(b[at + i]);
  return v;
}

}  // namespace

std::string ExtractZipMember(const std::string& zip, const std::string& member, const std::string& archive_name) {
  auto fail = [&](std::size_t offset, const std::string& cause) -> void {
    throw InputError(archive_name, "byte " + std::to_string(offset), "member '" + member + "': " + cause);
  };
  // End of central directory: the last signature PK\5\6 within the final 64 KiB + 22 bytes.
  if (zip.size() < 22) fail(0, "not a zip archive (too short)");
  std::size_t eocd = std::string::npos;
  for (std::size_t i = zip.size() - 22 + 1; i-- > 0 && zip.size() - i <= 65535 + 22;)
    if (Le(zip, i, 4) == 0x06054b50) {
      eocd = i;
      break;
    }
  if (eocd == std::string::npos) fail(zip.size(), "not a zip archive (no end of central directory)");
  const std::uint32_t entries = Le(zip, eocd + 10, 2);
  std::size_t at = Le(zip, eocd + 16, 4);
  for (std::uint32_t e = 0; e < entries; ++e) {
    if (at + 46 > zip.size() || Le(zip, at, 4) != 0x02014b50) fail(at, "bad central directory entry");
    const std::uint32_t method = Le(zip, at + 10, 2);
    const std::uint32_t compressed = Le(zip, at + 20, 4), size = Le(zip, at + 24, 4);
    const std::uint32_t name_len = Le(zip, at + 28, 2), extra_len = Le(zip, at + 30, 2), comment_len = Le(zip, at + 32, 2);
    const std::uint32_t local = Le(zip, at + 42, 4);
    if (at + 46 + name_len > zip.size()) fail(at, "central directory cut short");
    const std::string name = zip.substr(at + 46, name_len);
    // A member may sit in a folder inside the archive; match on the full name or its last part.
    const bool match = name == member || (name.size() > member.size() && name.ends_with("/" + member));
    if (match) {
      if (local + 30 > zip.size() || Le(zip, local, 4) != 0x04034b50) fail(local, "bad local header");
      const std::size_t data = local + 30 + Le(zip, local + 26, 2) + Le(zip, local + 28, 2);
      if (data + compressed > zip.size()) fail(data, "member data cut short");
      std::string out;
      if (method == 0) {
        out = zip.substr(data, size);
      } else if (method == 8) {
        try {
          out = Inflater(reinterpret_cast<const std::uint8_t*>(zip.data()) + data, compressed).Run(size);
        } catch (const InflateError& error) {
          fail(data, std::string("corrupt deflate data: ") + error.cause);
        }
      } else {
        fail(at, "compression method " + std::to_string(method) + " is not supported");
      }
      if (out.size() != size) fail(data, "unpacked size differs from the directory's");
      if (Crc32(out) != Le(zip, at + 16, 4)) fail(data, "CRC-32 mismatch");
      return out;
    }
    at += 46 + name_len + extra_len + comment_len;
  }
  fail(eocd, "not in the archive");
  return {};
}

}  // namespace viaface::synth
