// The binary container: a round trip of every dtype and field type, the golden byte layout,
// every refusal with its place, arrays refused before they are allocated, and the refusals that
// keep files canonical (re-encoding an accepted file gives its own bytes).
#include "viaface/base/binary_container.h"

#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "scratch_folder.h"
#include "viaface/base/checksum.h"
#include "viaface/base/error.h"

namespace viaface::base {
namespace {

using nlohmann::json;
using Bytes = std::vector<std::uint8_t>;

constexpr std::array<LegacyMagic, 1> kOldTestFormats{{{"OLDTEST1", 1}}};
constexpr ContainerKind kTestKind{.tag = "TESTKIND",
                                  .what = "test file",
                                  .version = 2,
                                  .oldest_version = 2,
                                  .rebuild_hint = "rebuild it with `make test`",
                                  .legacy = kOldTestFormats};

template <class T>
void Put(Bytes& bytes, std::size_t at, T value) {
  std::memcpy(bytes.data() + at, &value, sizeof(T));
}
template <class T>
T At(const Bytes& bytes, std::size_t at) {
  T value;
  std::memcpy(&value, bytes.data() + at, sizeof(T));
  return value;
}

/// A file assembled by hand: any header text and array bytes, a correct length and CRC.
Bytes Forge(const std::string& header, const Bytes& data) {
  Bytes bytes(32 + header.size() + data.size() + 4);
  std::memcpy(bytes.data(), "VIAFACE\0", 8);
  std::memcpy(bytes.data() + 8, kTestKind.tag.data(), 8);
  Put<std::uint32_t>(bytes, 16, kTestKind.version);
  Put<std::uint32_t>(bytes, 20, 0);
  Put<std::uint64_t>(bytes, 24, header.size());
  std::memcpy(bytes.data() + 32, header.data(), header.size());
  if (!data.empty()) std::memcpy(bytes.data() + 32 + header.size(), data.data(), data.size());
  Put<std::uint32_t>(bytes, bytes.size() - 4, Crc32(std::span(bytes).first(bytes.size() - 4)));
  return bytes;
}

/// One u16 array "a" of two values and a field x = 1.5.
Bytes SmallFile() {
  ContainerWriter w;
  const std::vector<std::uint16_t> a = {7, 65535};
  w.Add<std::uint16_t>("a", a, {2});
  return w.Encode(kTestKind, {{"x", 1.5}});
}

/// The file's header parsed, for forging variants of it.
json HeaderOf(const Bytes& bytes) {
  const auto length = At<std::uint64_t>(bytes, 24);
  return json::parse(bytes.begin() + 32, bytes.begin() + 32 + static_cast<std::ptrdiff_t>(length));
}
Bytes DataOf(const Bytes& bytes) {
  const auto length = At<std::uint64_t>(bytes, 24);
  return Bytes(bytes.begin() + 32 + static_cast<std::ptrdiff_t>(length), bytes.end() - 4);
}

/// Reading `bytes` (and then reading field x and array a, and finishing) fails; returns the
/// InputError's place and cause as "PLACE: CAUSE".
std::string Refusal(const Bytes& bytes) {
  try {
    ContainerReader r(bytes, "t.bin", kTestKind);
    const HeaderFields h = r.Header();
    (void)h.Get<double>("x");
    (void)r.ReadArray<std::uint16_t>("a", {2});
    r.Finish();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "t.bin");
    return e.place() + ": " + e.cause();
  }
  ADD_FAILURE() << "accepted";
  return {};
}

/// "PLACE: CAUSE" of the InputError `read` throws, or "accepted".
std::string RefusalOf(const std::function<void()>& read) {
  try {
    read();
  } catch (const InputError& e) {
    return e.place() + ": " + e.cause();
  }
  return "accepted";
}

#define EXPECT_CONTAINS(text, fragment) EXPECT_NE((text).find(fragment), std::string::npos) << (text)

TEST(BinaryContainer, EveryDtypeAndFieldTypeRoundTripsAndReencodesToTheSameBytes) {
  Eigen::MatrixXd m(2, 3);
  m << 1, 2, 3, 4, 5, 6.25;
  const Eigen::VectorXd v = Eigen::VectorXd::LinSpaced(4, -1.0, 1e300);
  const std::vector<float> f32 = {0.1f, -0.0f, std::numeric_limits<float>::max()};
  const std::vector<std::uint32_t> u32 = {0, 4294967295u};
  const std::vector<std::uint16_t> u16 = {1, 2, 3, 4, 5, 6};
  const std::vector<std::uint8_t> u8 = {255, 0, 7};
  const json header = {{"name", "ünïcode \"quoted\""},
                       {"count", -3},
                       {"big", std::uint64_t{18446744073709551615u}},
                       {"rate", 0.1},
                       {"gain", 0.3f},
                       {"flag", true},
                       {"none", nullptr},
                       {"names", {"a", "b"}},
                       {"grid", {1e-4, 10.0}},
                       {"triple", {1, 2, 3}},
                       {"nested", {{"list", json::array({{{"k", 1.0}}, {{"k", 2.0}}})}}}};
  const auto write = [&] {
    ContainerWriter w;
    w.AddMatrix("m", m);
    w.AddVector("v", v);
    w.Add<float>("f32", f32, {3});
    w.Add<std::uint32_t>("u32", u32, {2});
    w.Add<std::uint16_t>("u16", u16, {3, 2}, ArrayOrder::kRowMajor);
    w.Add<std::uint8_t>("u8", u8, {1, 3});
    return w.Encode(kTestKind, header);
  };
  const Bytes bytes = write();
  ContainerReader r(bytes, "t.bin", kTestKind);
  EXPECT_EQ(r.version(), 2u);
  const HeaderFields h = r.Header();
  EXPECT_EQ(h.Get<std::string>("name"), "ünïcode \"quoted\"");
  EXPECT_EQ(h.Get<int>("count"), -3);
  EXPECT_EQ(h.Get<std::uint64_t>("big"), 18446744073709551615u);
  EXPECT_EQ(h.Get<double>("rate"), 0.1);
  EXPECT_EQ(h.Get<float>("gain"), 0.3f);
  EXPECT_TRUE(h.Get<bool>("flag"));
  EXPECT_TRUE(h.IsNull("none"));
  EXPECT_EQ(h.Get<std::vector<std::string>>("names"), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(h.Get<std::vector<double>>("grid"), (std::vector<double>{1e-4, 10.0}));
  EXPECT_EQ((h.Get<std::array<int, 3>>("triple")), (std::array<int, 3>{1, 2, 3}));
  const std::vector<HeaderFields> list = h.Object("nested").Objects("list");
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[1].Get<double>("k"), 2.0);
  EXPECT_EQ(list[0].Get<double>("k"), 1.0);
  EXPECT_EQ(r.ReadMatrix("m", 2, 3), m);
  EXPECT_EQ(r.ReadVector("v", 4), v);
  const std::vector<float> f32_read = r.ReadArray<float>("f32", {3});
  EXPECT_EQ(std::memcmp(f32_read.data(), f32.data(), 12), 0);  // bit for bit, -0 included
  EXPECT_EQ(r.ReadArray<std::uint32_t>("u32", {2}), u32);
  EXPECT_EQ(r.ReadArray<std::uint16_t>("u16", {3, 2}, ArrayOrder::kRowMajor), u16);
  EXPECT_EQ(r.ArrayShape("u8"), (std::vector<std::uint64_t>{1, 3}));
  EXPECT_EQ(r.ReadArray<std::uint8_t>("u8", {1, 3}), u8);
  r.Finish();
  EXPECT_EQ(write(), bytes);
}

TEST(BinaryContainer, TheBytesFollowTheDocumentedLayout) {
  const Bytes bytes = SmallFile();
  const std::string header =
      R"({"arrays":[{"bytes":4,"dtype":"u16","name":"a","offset":0,"order":"column-major","shape":[2]}],)"
      R"("data_bytes":4,"x":1.5})";
  ASSERT_EQ(bytes.size(), 32 + header.size() + 4 + 4);
  EXPECT_EQ(std::string(bytes.begin(), bytes.begin() + 16), std::string("VIAFACE\0TESTKIND", 16));
  EXPECT_EQ(At<std::uint32_t>(bytes, 16), 2u);
  EXPECT_EQ(At<std::uint32_t>(bytes, 20), 0u);
  EXPECT_EQ(At<std::uint64_t>(bytes, 24), header.size());
  EXPECT_EQ(std::string(bytes.begin() + 32, bytes.begin() + 32 + static_cast<std::ptrdiff_t>(header.size())), header);
  const std::size_t data = 32 + header.size();
  EXPECT_EQ((Bytes(bytes.begin() + data, bytes.begin() + data + 4)), (Bytes{7, 0, 0xFF, 0xFF}));
  EXPECT_EQ(At<std::uint32_t>(bytes, bytes.size() - 4), Crc32(std::span(bytes).first(bytes.size() - 4)));
  EXPECT_EQ(Forge(header, {7, 0, 0xFF, 0xFF}), bytes);
}

TEST(BinaryContainer, TheMagicVersionAndFlagsAreCheckedWhereTheyLie) {
  const Bytes good = SmallFile();
  EXPECT_EQ(Refusal(Bytes(good.begin(), good.begin() + 5)), "byte offset 5: truncated: the file ends inside its magic number");
  EXPECT_EQ(Refusal({}), "byte offset 0: truncated: the file ends inside its magic number");
  Bytes other = good;
  other[1] = 'X';
  EXPECT_EQ(Refusal(other), "byte offset 0: not a viaface test file (no \"VIAFACE\\0TESTKIND\" magic)");
  other = good;
  std::memcpy(other.data() + 8, "FACEMODL", 8);
  EXPECT_EQ(Refusal(other),
            "byte offset 8: not a viaface test file: a viaface file of kind \"FACEMODL\", expected \"VIAFACE\\0TESTKIND\"");
  // Cut inside another kind's tag (found by the fuzzer: the message read past the end).
  const Bytes short_other = {'V', 'I', 'A', 'F', 'A', 'C', 'E', 0, 'V', 'I', 'A', 'C', '9'};
  EXPECT_EQ(Refusal(short_other),
            "byte offset 8: not a viaface test file: a viaface file of kind \"VIAC9\", expected \"VIAFACE\\0TESTKIND\"");
  EXPECT_EQ(Refusal(Bytes(good.begin(), good.begin() + 20)),
            "byte offset 20: truncated: the file ends inside its 32-byte preamble");
  Bytes version = good;
  Put<std::uint32_t>(version, 16, 3);
  EXPECT_EQ(Refusal(version), "byte offset 16: was written by a newer viaface (format 3); this build reads format 2");
  Put<std::uint32_t>(version, 16, 1);
  EXPECT_EQ(Refusal(version), "byte offset 16: an older viaface test file (format 1); rebuild it with `make test`");
  Put<std::uint32_t>(version, 16, 0);
  EXPECT_EQ(Refusal(version), "byte offset 16: format version 0 does not exist");
  Bytes flags = good;
  Put<std::uint32_t>(flags, 20, 4);
  EXPECT_EQ(Refusal(flags), "byte offset 20: unknown flags 4 (format 2 defines none)");
}

TEST(BinaryContainer, AFormatFromBeforeTheContainerIsRefusedWithTheRebuildHint) {
  Bytes old = {'O', 'L', 'D', 'T', 'E', 'S', 'T', '1', 1, 0, 0, 0};
  EXPECT_EQ(Refusal(old), "byte offset 0: an older viaface test file (format 1); rebuild it with `make test`");
}

TEST(BinaryContainer, LengthsAndTheChecksumAreCheckedWithTheirPlaces) {
  const Bytes good = SmallFile();
  Bytes header_length = good;
  Put<std::uint64_t>(header_length, 24, 1000);
  EXPECT_CONTAINS(Refusal(header_length), "byte offset 24: truncated: the 1000-byte JSON header runs past the end");
  const Bytes cut(good.begin(), good.end() - 2);
  EXPECT_EQ(Refusal(cut), "byte offset " + std::to_string(cut.size()) + ": truncated: the header describes " +
                              std::to_string(good.size()) + " bytes, the file has " + std::to_string(cut.size()));
  Bytes longer = good;
  longer.push_back(0);
  EXPECT_EQ(Refusal(longer), "byte offset " + std::to_string(good.size()) + ": 1 unexpected bytes after the checksum");
  Bytes flipped = good;
  flipped[good.size() - 6] ^= 1;  // an array byte
  EXPECT_CONTAINS(Refusal(flipped), "byte offset " + std::to_string(good.size() - 4) + ": checksum mismatch (stored ");
  EXPECT_EQ(Refusal(Forge("[1,2,3]", {})), "byte offset 32: the JSON header is not a valid JSON object");
  EXPECT_EQ(Refusal(Forge("{\"x\":", {})), "byte offset 32: the JSON header is not a valid JSON object");
  // A number beyond float64 (nlohmann/json throws out_of_range for it unless told not to).
  EXPECT_EQ(Refusal(Forge("{\"x\":1e999}", {})), "byte offset 32: the JSON header is not a valid JSON object");
}

TEST(BinaryContainer, TheArrayIndexMustDescribeTheArraySectionExactly) {
  const Bytes good = SmallFile();
  const Bytes data = DataOf(good);
  auto with = [&](const std::function<void(json&)>& change) {
    json h = HeaderOf(good);
    change(h);
    return Refusal(Forge(h.dump(), data));
  };
  EXPECT_EQ(with([](json& h) { h["arrays"][0]["dtype"] = "f16"; }),
            "header field 'arrays[0].dtype': 'f16' is not one of f64, f32, u32, u16, u8");
  EXPECT_EQ(with([](json& h) { h["arrays"][0]["order"] = "diagonal"; }),
            "header field 'arrays[0].order': 'diagonal' is neither column-major nor row-major");
  EXPECT_EQ(with([](json& h) { h["arrays"][0]["bytes"] = 3; }),
            "header field 'arrays[0].bytes': is 3, but shape [2] of u16 takes 4");
  EXPECT_EQ(with([](json& h) { h["arrays"][0]["shape"] = {"two"}; }),
            "header field 'arrays[0].shape': is a list, expected a list, each an integer in [0, 18446744073709551615]");
  EXPECT_EQ(with([](json& h) { h["arrays"][0].erase("offset"); }), "header field 'arrays[0].offset': is missing");
  EXPECT_EQ(with([](json& h) { h["data_bytes"] = 5; }),
            "byte offset " + std::to_string(good.size()) + ": truncated: the header describes " +
                std::to_string(good.size() + 1) + " bytes, the file has " + std::to_string(good.size()));
  // Back to back in header order: an array that starts elsewhere, even inside the section.
  ContainerWriter two;
  two.Add<std::uint16_t>("a", std::vector<std::uint16_t>{7, 65535}, {2});
  two.Add<std::uint8_t>("b", std::vector<std::uint8_t>{1, 2}, {2});
  const Bytes pair = two.Encode(kTestKind, {{"x", 1.5}});
  json h = HeaderOf(pair);
  h["arrays"][1]["offset"] = 2;
  EXPECT_EQ(Refusal(Forge(h.dump(), DataOf(pair))),
            "header field 'arrays[1].offset': is 2, expected 4: the arrays lie back to back in the order of the list");
  h = HeaderOf(pair);
  h["arrays"][1]["name"] = "a";
  EXPECT_EQ(Refusal(Forge(h.dump(), DataOf(pair))), "header field 'arrays[1].name': array 'a' appears twice");
  h = HeaderOf(pair);
  h["arrays"].erase(1);
  EXPECT_EQ(Refusal(Forge(h.dump(), DataOf(pair))), "header field 'data_bytes': is 6, but the arrays hold 4 bytes");
}

TEST(BinaryContainer, AnArrayThatCannotFitInTheFileIsRefusedBeforeAnythingIsAllocated) {
  const Bytes good = SmallFile();
  json h = HeaderOf(good);
  // 2^32 × 2^32 doubles: 1.5·10²⁰ bytes; allocating would throw std::bad_alloc instead.
  h["arrays"][0] = {{"name", "a"}, {"dtype", "f64"}, {"shape", {4294967296u, 4294967296u}},
                    {"order", "column-major"}, {"offset", 0}, {"bytes", 4}};
  EXPECT_EQ(Refusal(Forge(h.dump(), DataOf(good))),
            "array 'a': its shape [4294967296, 4294967296] of f64 needs 1.476e+20 bytes, more than the whole array "
            "section (4 bytes)");
  // A reader asking for a huge array where the file holds a small one.
  ContainerReader r(good, "t.bin", kTestKind);
  EXPECT_EQ(RefusalOf([&] { r.ReadMatrix("a", std::int64_t{1} << 40, std::int64_t{1} << 40); }),
            "array 'a': has dtype 'u16', expected 'f64'");
  EXPECT_EQ(RefusalOf([&] { r.ReadArray<std::uint16_t>("a", {std::int64_t{1} << 40, std::int64_t{1} << 40}); }),
            "array 'a': has shape [2], expected [1099511627776, 1099511627776]");
}

TEST(BinaryContainer, ArrayReadsCheckDtypeShapeOrderAndPresence) {
  const Bytes good = SmallFile();
  ContainerReader r(good, "t.bin", kTestKind);
  EXPECT_EQ(RefusalOf([&] { r.ReadArray<std::uint32_t>("a", {2}); }), "array 'a': has dtype 'u16', expected 'u32'");
  EXPECT_EQ(RefusalOf([&] { r.ReadArray<std::uint16_t>("a", {1, 2}); }), "array 'a': has shape [2], expected [1, 2]");
  EXPECT_EQ(RefusalOf([&] { r.ReadArray<std::uint16_t>("a", {-2}); }), "array 'a': has shape [2], expected [-2]");
  EXPECT_EQ(RefusalOf([&] { r.ReadArray<std::uint16_t>("a", {2}, ArrayOrder::kRowMajor); }),
            "array 'a': is column-major, expected row-major");
  EXPECT_EQ(RefusalOf([&] { r.ReadVector("b", 2); }), "header field 'arrays': array 'b' is missing");
  EXPECT_EQ(RefusalOf([&] { r.ArrayShape("b"); }), "header field 'arrays': array 'b' is missing");
}

TEST(BinaryContainer, FieldReadsAreStrictAndNameTheFieldByItsPath) {
  ContainerWriter w;
  const Bytes bytes = w.Encode(
      kTestKind, {{"count", 60}, {"rate", 60.0}, {"tenth", 0.1}, {"markers", {{{"role", "face"}}, {{"name", "x"}}}},
                  {"text", "t"}, {"big", 5000000000}, {"negative", -1}});
  ContainerReader r(bytes, "t.bin", kTestKind);
  const HeaderFields h = r.Header();
  EXPECT_EQ(RefusalOf([&] { h.Get<double>("count"); }), "header field 'count': is the integer 60, expected a float64 number (with a decimal point)");
  EXPECT_EQ(RefusalOf([&] { h.Get<int>("rate"); }), "header field 'rate': is the double 60.0, expected an integer in [-2147483648, 2147483647]");
  EXPECT_EQ(RefusalOf([&] { h.Get<float>("tenth"); }), "header field 'tenth': is the double 0.1, expected a float32 number");
  EXPECT_EQ(RefusalOf([&] { h.Get<int>("big"); }), "header field 'big': is the integer 5000000000, expected an integer in [-2147483648, 2147483647]");
  EXPECT_EQ(RefusalOf([&] { h.Get<std::uint32_t>("negative"); }), "header field 'negative': is the integer -1, expected an integer in [0, 4294967295]");
  EXPECT_EQ(RefusalOf([&] { h.Get<std::string>("missing"); }), "header field 'missing': is missing");
  EXPECT_EQ(RefusalOf([&] { h.Object("text"); }), "header field 'text': is a string, expected an object");
  EXPECT_EQ(RefusalOf([&] { h.Objects("markers")[1].Get<std::string>("role"); }), "header field 'markers[1].role': is missing");
  EXPECT_EQ(RefusalOf([&] { h.Objects("markers")[0].Get<int>("role"); }),
            "header field 'markers[0].role': is a string, expected an integer in [-2147483648, 2147483647]");
  EXPECT_EQ(RefusalOf([&] { h.Objects("markers")[0].Fail("role", "is 'nose'"); }), "header field 'markers[0].role': is 'nose'");
}

TEST(BinaryContainer, AHeaderThatIsNotTheWritersOwnDumpIsRefused) {
  const Bytes good = SmallFile();
  const std::string canonical = HeaderOf(good).dump();
  // Spaces, keys out of order, a number in another spelling: each would re-encode differently.
  std::string spaced = canonical;
  spaced.insert(spaced.find("\"data_bytes\""), " ");
  EXPECT_CONTAINS(Refusal(Forge(spaced, DataOf(good))),
                  "byte offset " + std::to_string(32 + canonical.find("\"data_bytes\"")) +
                      ": the JSON header is not in the form viaface writes");
  std::string reordered = canonical;
  reordered.replace(reordered.find(",\"x\":1.5}"), 9, "}");
  reordered.insert(1, "\"x\":1.5,");
  EXPECT_CONTAINS(Refusal(Forge(reordered, DataOf(good))), "byte offset 34: the JSON header is not in the form");
  std::string spelled = canonical;
  spelled.replace(spelled.find("1.5"), 3, "15e-1");
  EXPECT_CONTAINS(Refusal(Forge(spelled, DataOf(good))), "the JSON header is not in the form viaface writes");
  std::string escaped = canonical;
  escaped.replace(escaped.find("\"x\""), 3, "\"\\u0078\"");
  EXPECT_CONTAINS(Refusal(Forge(escaped, DataOf(good))), "the JSON header is not in the form viaface writes");
}

TEST(BinaryContainer, FieldsAndArraysTheKindDidNotReadAreRefused) {
  ContainerWriter w;
  w.Add<std::uint16_t>("a", std::vector<std::uint16_t>{7, 65535}, {2});
  EXPECT_EQ(Refusal(w.Encode(kTestKind, {{"x", 1.5}, {"colour", "red"}})),
            "header field 'colour': is not a field of a format-2 test file");
  w.Add<std::uint8_t>("extra", std::vector<std::uint8_t>{1}, {1});
  EXPECT_EQ(Refusal(w.Encode(kTestKind, {{"x", 1.5}})), "array 'extra': is not an array of a format-2 test file");
  // In a nested object the kind entered, too; an object read whole as a value is not entered.
  ContainerWriter nested;
  const Bytes bytes = nested.Encode(kTestKind, {{"o", {{"k", 1}, {"unknown", 2}}}});
  ContainerReader r(bytes, "t.bin", kTestKind);
  EXPECT_EQ(r.Header().Object("o").Get<int>("k"), 1);
  EXPECT_EQ(RefusalOf([&] { r.Finish(); }), "header field 'o.unknown': is not a field of a format-2 test file");
}

TEST(BinaryContainer, TheWriterRefusesWhatCouldNotBeReadBack) {
  ContainerWriter w;
  EXPECT_THROW(w.Add<std::uint8_t>("a", std::vector<std::uint8_t>{1, 2, 3}, {2}), std::invalid_argument);
  EXPECT_THROW(w.Encode(kTestKind, {{"rate", std::numeric_limits<double>::quiet_NaN()}}), std::invalid_argument);
  EXPECT_THROW(w.Encode(kTestKind, {{"list", {1.0, std::numeric_limits<double>::infinity()}}}), std::invalid_argument);
  EXPECT_THROW(w.Encode(kTestKind, {{"text", "caf\xE9"}}), std::invalid_argument);
  EXPECT_THROW(w.Encode(kTestKind, {{"arrays", 1}}), std::logic_error);
}

TEST(BinaryContainer, FilesAreWrittenAtomicallyAndReadBack) {
  const testing::ScratchFolder dir("binary-container");
  ContainerWriter w;
  w.AddVector("v", Eigen::Vector3d(1, 2, 3));
  w.Write(dir / "v.bin", kTestKind, {{"x", 1.5}});
  ContainerReader r(dir / "v.bin", kTestKind);
  EXPECT_EQ(r.file(), (dir / "v.bin").string());
  EXPECT_EQ(r.ReadVector("v", 3), Eigen::Vector3d(1, 2, 3));
  EXPECT_THROW(w.Write(dir / "no" / "v.bin", kTestKind, {}), InputError);
  EXPECT_EQ(RefusalOf([&] { ContainerReader absent(dir / "absent.bin", kTestKind); }), ": no such file");
}

}  // namespace
}  // namespace viaface::base
