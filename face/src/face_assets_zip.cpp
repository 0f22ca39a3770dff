// Reading one member out of a zip archive in memory: the central directory (PKWARE APPNOTE
// 4.3.12–4.3.16) parsed here, the raw DEFLATE data (RFC 1951) inflated by zlib. Only what the
// TalkingHead targets zip needs: stored or deflated members, no zip64. The sizes in the
// directory come from a downloaded file, so none is trusted before it is checked: the member's
// output is capped at the size the directory states, and a stated size that no DEFLATE stream
// of the member's compressed length could reach (ratio above 1032:1) or above kMaxMemberBytes
// is refused before anything is allocated.
#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <string>

#include "viaface/base/checksum.h"
#include "viaface/base/error.h"
#include "viaface/face/face_assets.h"

namespace viaface::face {

namespace {

// DEFLATE's best case: a 258-byte match in about 2 bits, so at most about 1032 output bytes per
// input byte (zlib's technical notes); a little slack for the block headers of tiny members.
constexpr std::uint64_t kMaxDeflateRatio = 1032;
constexpr std::uint64_t kDeflateSlackBytes = 1024;

std::uint32_t Le(const std::string& b, std::size_t at, int bytes) {
  std::uint32_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | static_cast<std::uint8_t>(b[at + i]);
  return v;
}

struct InflateFailure {
  std::string cause;
};

/// Inflates raw DEFLATE data into exactly `size` bytes; InflateFailure when the data is corrupt,
/// ends early, or would give more than `size` bytes.
std::string InflateRaw(const std::uint8_t* data, std::size_t compressed, std::size_t size) {
  z_stream stream{};
  if (inflateInit2(&stream, -MAX_WBITS) != Z_OK) throw InflateFailure{"zlib cannot start inflating"};
  std::string out(size, '\0');  // size is checked against kMaxMemberBytes and the ratio before this
  stream.next_in = const_cast<Bytef*>(data);
  stream.avail_in = static_cast<uInt>(compressed);
  stream.next_out = reinterpret_cast<Bytef*>(out.data());
  stream.avail_out = static_cast<uInt>(size);
  const int status = inflate(&stream, Z_FINISH);
  const std::size_t produced = size - stream.avail_out;
  const std::string message = stream.msg != nullptr ? stream.msg : "";
  inflateEnd(&stream);
  if (status == Z_STREAM_END) {
    if (produced != size) throw InflateFailure{"unpacked size differs from the directory's"};
    return out;
  }
  if (status == Z_BUF_ERROR && stream.avail_out == 0)
    throw InflateFailure{"unpacks to more than the directory's " + std::to_string(size) + " bytes"};
  if (status == Z_BUF_ERROR) throw InflateFailure{"compressed data ends early"};
  throw InflateFailure{"corrupt deflate data" + (message.empty() ? std::string() : ": " + message)};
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
      if (compressed == 0xFFFFFFFFu || size == 0xFFFFFFFFu) fail(at, "zip64 members are not supported");
      if (size > kMaxMemberBytes) {
        fail(at, "the directory says it unpacks to " + std::to_string(size) + " bytes, more than the " +
                     std::to_string(kMaxMemberBytes) + " an asset may have");
      }
      if (local + std::uint64_t{30} > zip.size() || Le(zip, local, 4) != 0x04034b50) fail(local, "bad local header");
      const std::size_t data = local + 30 + Le(zip, local + 26, 2) + Le(zip, local + 28, 2);
      if (data + std::uint64_t{compressed} > zip.size()) fail(data, "member data cut short");
      std::string out;
      if (method == 0) {
        if (compressed != size) fail(at, "a stored member whose sizes differ in the directory");
        out = zip.substr(data, size);
      } else if (method == 8) {
        if (size > kMaxDeflateRatio * std::uint64_t{compressed} + kDeflateSlackBytes) {
          fail(at, "the directory says " + std::to_string(compressed) + " compressed bytes unpack to " +
                       std::to_string(size) + ", more than DEFLATE can give");
        }
        try {
          out = InflateRaw(reinterpret_cast<const std::uint8_t*>(zip.data()) + data, compressed, size);
        } catch (const InflateFailure& failure) {
          fail(data, failure.cause);
        }
      } else {
        fail(at, "compression method " + std::to_string(method) + " is not supported");
      }
      if (base::Crc32(out) != Le(zip, at + 16, 4)) fail(data, "CRC-32 mismatch");
      return out;
    }
    at += 46 + name_len + extra_len + comment_len;
  }
  fail(eocd, "not in the archive");
  return {};
}

}  // namespace viaface::face
