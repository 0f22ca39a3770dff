// The .codex file: round trip (contents within float32 precision, re-encoding byte-identical),
// the documented header and arrays (docs/codex.md), every truncation and every flipped byte
// refused with an InputError at a byte offset, a newer and an older version, counts larger than
// the arrays, impossible and non-canonical contents, file I/O, and the JSON dump.
#include "viaface/codex/codex_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <tuple>
#include <vector>

#include "test_assets.h"
#include "viaface/base/checksum.h"
#include "viaface/base/error.h"

namespace viaface::codex {
namespace {

using Bytes = std::vector<std::uint8_t>;

CodexUtterance Utterance(const std::string& id, const std::vector<int>& phones, const std::vector<double>& bounds,
                         const std::vector<double>& via_times, int channels, double phase) {
  CodexUtterance u;
  u.id = id;
  u.text = "Text of " + id + ", with UTF-8: \xC3\xA9t\xC3\xA9 \xE3\x81\x82";
  for (std::size_t i = 0; i < phones.size(); ++i) u.phones.push_back({phones[i], bounds[i], bounds[i + 1]});
  u.via.times = via_times;
  u.via.positions.resize(static_cast<Eigen::Index>(via_times.size()), channels);
  for (Eigen::Index i = 0; i < u.via.positions.rows(); ++i) {
    for (Eigen::Index c = 0; c < channels; ++c) u.via.positions(i, c) = 30.0 * std::sin(phase + 0.7 * i + 1.3 * c) + c;
  }
  return u;
}

Codex SampleCodex() {
  CodexContents c;
  c.phones = {"pau", "b", "aa", "N"};
  CodexChannels& ch = c.channels;
  ch.basis = ChannelBasis::kFaceCoefficients;
  ch.model_name = "builtin";
  ch.model_fingerprint = "sha256:00ff";
  ch.channel_names = {"c1", "c2", "c3"};
  ch.marker_names = {"LIP_UPPER", "LIP_LOWER"};
  ch.output_map.resize(6, 3);
  for (int r = 0; r < 6; ++r) {
    for (int k = 0; k < 3; ++k) ch.output_map(r, k) = 0.1 * (r + 1) - 0.37 * k;
  }
  ch.output_offset = Eigen::VectorXd::LinSpaced(6, -40.0, 95.5);
  ch.neutral_markers = Eigen::VectorXd::LinSpaced(6, -39.0, 96.25);
  ch.rate_hz = 60;
  ch.error_bound_mm = 0.5;
  // Utterances late in a long recording, so times rely on the per-utterance origin.
  c.utterances.push_back(Utterance("en_0001", {0, 1, 2, 0}, {1000.0, 1000.1, 1000.25, 1000.5, 1000.7},
                                   {1000.0, 1000.05, 1000.1, 1000.3, 1000.45, 1000.7}, 3, 0.0));
  c.utterances.push_back(Utterance("en_0002", {0, 3, 2, 0}, {2.5, 2.6, 2.7, 3.0, 3.3}, {2.5, 2.75, 3.1, 3.3}, 3, 1.0));
  c.head_motion.rate_hz = 60;
  c.head_motion.pose.resize(5, 6);
  for (int f = 0; f < 5; ++f) {
    for (int k = 0; k < 6; ++k) c.head_motion.pose(f, k) = 0.01 * f - 0.5 * k;
  }
  CodexProvenance& p = c.provenance;
  p.corpus_kind = "simulated";
  p.corpus_generator = "viaface corpus simulate";
  p.corpus_version = "3";
  p.corpus_seed = 1926;
  p.corpus_source = "default-b1926be42e12a45c/en";
  p.speaker = "sim-en";
  p.language = "en";
  p.builder = "viaface codex build 1";
  p.build_options = "error 0.5 mm, coefficients, no refinement";
  return Codex::FromContents(std::move(c));
}

std::uint32_t ReadU32(const Bytes& b, std::size_t at) {
  return b[at] | (b[at + 1] << 8) | (b[at + 2] << 16) | (static_cast<std::uint32_t>(b[at + 3]) << 24);
}
std::uint64_t ReadU64(const Bytes& b, std::size_t at) {
  return ReadU32(b, at) | (static_cast<std::uint64_t>(ReadU32(b, at + 4)) << 32);
}
void PutU32(Bytes& b, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void FixCrc(Bytes& b) { PutU32(b, b.size() - 4, base::Crc32(std::span(b).first(b.size() - 4))); }

nlohmann::json HeaderOf(const Bytes& b) {
  return nlohmann::json::parse(b.begin() + 32, b.begin() + 32 + static_cast<std::ptrdiff_t>(ReadU64(b, 24)));
}
/// The file with another JSON header text, the header length and the CRC repaired.
Bytes WithHeaderText(const Bytes& b, const std::string& text) {
  const std::size_t old_length = ReadU64(b, 24), rest = b.size() - 32 - old_length;
  Bytes out(32 + text.size() + rest);
  std::memcpy(out.data(), b.data(), 24);
  for (int i = 0; i < 8; ++i) out[24 + i] = static_cast<std::uint8_t>(static_cast<std::uint64_t>(text.size()) >> (8 * i));
  std::memcpy(out.data() + 32, text.data(), text.size());
  std::memcpy(out.data() + 32 + text.size(), b.data() + 32 + old_length, rest);
  FixCrc(out);
  return out;
}
/// The file with its JSON header changed by `change`.
Bytes WithHeader(const Bytes& b, const std::function<void(nlohmann::json&)>& change) {
  nlohmann::json header = HeaderOf(b);
  change(header);
  return WithHeaderText(b, header.dump());
}
/// The file offset of array `name`.
std::size_t ArrayAt(const Bytes& b, const std::string& name) {
  const nlohmann::json header = HeaderOf(b);
  for (const nlohmann::json& a : header["arrays"]) {
    if (a["name"] == name) return 32 + ReadU64(b, 24) + a["offset"].get<std::size_t>();
  }
  ADD_FAILURE() << "no array " << name;
  return 0;
}

/// The decoder must refuse `bytes` with an InputError; returns "PLACE: CAUSE".
std::string Refusal(const Bytes& bytes) {
  try {
    DecodeCodex(bytes, "t.codex");
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "t.codex");
    return e.place() + ": " + e.cause();
  }
  ADD_FAILURE() << "accepted";
  return {};
}

TEST(CodexFileTest, RoundTripKeepsContentsWithinFloat32AndReencodesByteIdentical) {
  const Codex original = SampleCodex();
  const Bytes bytes = EncodeCodex(original);
  const Codex decoded = DecodeCodex(bytes, "t.codex");
  const CodexContents& a = original.contents();
  const CodexContents& b = decoded.contents();
  EXPECT_EQ(a.phones, b.phones);
  EXPECT_EQ(a.channels.basis, b.channels.basis);
  EXPECT_EQ(a.channels.model_name, b.channels.model_name);
  EXPECT_EQ(a.channels.model_fingerprint, b.channels.model_fingerprint);
  EXPECT_EQ(a.channels.channel_names, b.channels.channel_names);
  EXPECT_EQ(a.channels.marker_names, b.channels.marker_names);
  EXPECT_EQ(a.channels.output_map, b.channels.output_map);  // float64: exact
  EXPECT_EQ(a.channels.output_offset, b.channels.output_offset);
  EXPECT_EQ(a.channels.neutral_markers, b.channels.neutral_markers);
  EXPECT_EQ(a.channels.rate_hz, b.channels.rate_hz);
  EXPECT_EQ(a.channels.error_bound_mm, b.channels.error_bound_mm);
  EXPECT_EQ(a.provenance.corpus_kind, b.provenance.corpus_kind);
  EXPECT_EQ(a.provenance.corpus_generator, b.provenance.corpus_generator);
  EXPECT_EQ(a.provenance.corpus_version, b.provenance.corpus_version);
  EXPECT_EQ(a.provenance.corpus_seed, b.provenance.corpus_seed);
  EXPECT_EQ(a.provenance.corpus_source, b.provenance.corpus_source);
  EXPECT_EQ(a.provenance.speaker, b.provenance.speaker);
  EXPECT_EQ(a.provenance.language, b.provenance.language);
  EXPECT_EQ(a.provenance.builder, b.provenance.builder);
  EXPECT_EQ(a.provenance.build_options, b.provenance.build_options);
  ASSERT_EQ(a.utterances.size(), b.utterances.size());
  for (std::size_t k = 0; k < a.utterances.size(); ++k) {
    const CodexUtterance& x = a.utterances[k];
    const CodexUtterance& y = b.utterances[k];
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.text, y.text);
    ASSERT_EQ(x.phones.size(), y.phones.size());
    EXPECT_EQ(x.phones.front().start_s, y.phones.front().start_s);  // the origin is float64
    for (std::size_t i = 0; i < x.phones.size(); ++i) {
      EXPECT_EQ(x.phones[i].phone, y.phones[i].phone);
      // float32 offsets from the origin: half an ulp of a value below 1 s is < 6e-8 s.
      EXPECT_NEAR(x.phones[i].end_s, y.phones[i].end_s, 1e-7);
      EXPECT_NEAR(x.phones[i].start_s, y.phones[i].start_s, 1e-7);
    }
    ASSERT_EQ(x.via.times.size(), y.via.times.size());
    for (std::size_t i = 0; i < x.via.times.size(); ++i) EXPECT_NEAR(x.via.times[i], y.via.times[i], 1e-7);
    ASSERT_EQ(x.via.positions.rows(), y.via.positions.rows());
    EXPECT_LE((x.via.positions - y.via.positions).cwiseAbs().maxCoeff(), 40.0 * 6e-8);
  }
  EXPECT_EQ(b.head_motion.rate_hz, 60);
  EXPECT_LE((a.head_motion.pose - b.head_motion.pose).cwiseAbs().maxCoeff(), 3.0 * 6e-8);
  EXPECT_EQ(decoded.tokens().size(), original.tokens().size());
  EXPECT_EQ(decoded.triphone_count(), original.triphone_count());
  EXPECT_EQ(EncodeCodex(decoded), bytes);
  EXPECT_EQ(EncodeCodex(original), bytes);  // deterministic
}

TEST(CodexFileTest, FileIsTheContainerWithTheDocumentedHeaderAndArrays) {
  const Bytes bytes = EncodeCodex(SampleCodex());
  ASSERT_GT(bytes.size(), 36u);
  EXPECT_EQ(std::string(bytes.begin(), bytes.begin() + 16), std::string("VIAFACE\0VIACODEX", 16));
  EXPECT_EQ(ReadU32(bytes, 16), kCodexFileVersion);
  EXPECT_EQ(ReadU32(bytes, 20), 0u);
  EXPECT_EQ(ReadU32(bytes, bytes.size() - 4), base::Crc32(std::span(bytes).first(bytes.size() - 4)));
  const nlohmann::json h = HeaderOf(bytes);
  EXPECT_EQ(h["format"], "viaface codex");
  EXPECT_EQ(h["phones"], nlohmann::json({"pau", "b", "aa", "N"}));
  EXPECT_EQ(h["channels"]["basis"], "coefficients");
  EXPECT_EQ(h["channels"]["model_name"], "builtin");
  EXPECT_EQ(h["channels"]["rate_hz"], 60.0);
  EXPECT_EQ(h["provenance"]["corpus_seed"], 1926);
  EXPECT_EQ(h["utterances"][0], nlohmann::json({{"id", "en_0001"},
                                                {"text", SampleCodex().utterances()[0].text},
                                                {"phone_count", 4},
                                                {"via_point_count", 6}}));
  EXPECT_EQ(h["head_motion"], nlohmann::json({{"rate_hz", 60.0}}));
  // The arrays, in this order, with these dtypes and shapes (10 via points of 3 channels).
  const std::vector<std::tuple<std::string, std::string, nlohmann::json, std::string>> expected = {
      {"output_map", "f64", {6, 3}, "column-major"},     {"output_offset", "f64", {6}, "column-major"},
      {"neutral_markers", "f64", {6}, "column-major"},   {"utterance_origins", "f64", {2}, "column-major"},
      {"phone_indices", "u16", {8}, "column-major"},     {"phone_ends", "f32", {8}, "column-major"},
      {"via_times", "f32", {10}, "column-major"},        {"via_positions", "f32", {10, 3}, "row-major"},
      {"head_pose", "f32", {5, 6}, "row-major"}};
  ASSERT_EQ(h["arrays"].size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const auto& [name, dtype, shape, order] = expected[i];
    EXPECT_EQ(h["arrays"][i]["name"], name);
    EXPECT_EQ(h["arrays"][i]["dtype"], dtype) << name;
    EXPECT_EQ(h["arrays"][i]["shape"], shape) << name;
    EXPECT_EQ(h["arrays"][i]["order"], order) << name;
  }
  // The origins are the first phones' starts; the first phone ends are offsets from them.
  double origin = 0;
  std::memcpy(&origin, bytes.data() + ArrayAt(bytes, "utterance_origins"), 8);
  EXPECT_EQ(origin, 1000.0);
  float end = 0;
  std::memcpy(&end, bytes.data() + ArrayAt(bytes, "phone_ends"), 4);
  EXPECT_EQ(end, static_cast<float>(1000.1 - 1000.0));
  EXPECT_EQ(bytes[ArrayAt(bytes, "phone_indices") + 2], 1);  // en_0001's second phone, "b"
}

TEST(CodexFileTest, EveryTruncationIsACleanInputError) {
  const Bytes bytes = EncodeCodex(SampleCodex());
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    const std::string message = Refusal(Bytes(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(n)));
    EXPECT_NE(message.find("byte offset "), std::string::npos) << n << ": " << message;
    EXPECT_NE(message.find("truncated"), std::string::npos) << n << ": " << message;
  }
}

TEST(CodexFileTest, EveryFlippedByteIsRefusedAndPastThePreambleByTheCrc) {
  const Bytes bytes = EncodeCodex(SampleCodex());
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    Bytes bad = bytes;
    bad[i] ^= 0x20;
    const std::string message = Refusal(bad);
    if (i < 16) {
      EXPECT_NE(message.find("not a viaface codex file"), std::string::npos) << i << ": " << message;
    } else if (i >= 32) {
      EXPECT_NE(message.find("checksum mismatch"), std::string::npos) << i << ": " << message;
    }
  }
}

TEST(CodexFileTest, ANewerVersionIsRefusedNamingBothVersionsAndAnOlderOneSaysHowToRebuild) {
  Bytes bytes = EncodeCodex(SampleCodex());
  PutU32(bytes, 16, 3);
  FixCrc(bytes);
  EXPECT_EQ(Refusal(bytes), "byte offset 16: was written by a newer viaface (format 3); this build reads format 2");
  PutU32(bytes, 16, 0);
  FixCrc(bytes);
  EXPECT_EQ(Refusal(bytes), "byte offset 16: format version 0 does not exist");
  const std::string rebuild =
      "rebuild it with `viaface codex build CORPUS -o FILE`; the default codex rebuilds itself";
  PutU32(bytes, 16, 1);
  FixCrc(bytes);
  EXPECT_EQ(Refusal(bytes), "byte offset 16: an older viaface codex file (format 1); " + rebuild);
  // Format 1 had a magic of its own.
  const Bytes format1 = {'V', 'I', 'A', 'F', 'C', 'O', 'D', 'X', 1, 0, 0, 0, 24, 0, 0, 0, 0, 0, 0, 0};
  EXPECT_EQ(Refusal(format1), "byte offset 0: an older viaface codex file (format 1); " + rebuild);
}

TEST(CodexFileTest, CountsLargerThanTheArraysAreRefusedBeforeAllocating) {
  const Bytes bytes = EncodeCodex(SampleCodex());
  EXPECT_EQ(Refusal(WithHeader(bytes, [](nlohmann::json& h) { h["utterances"][1]["phone_count"] = 4294967295u; })),
            "header field 'utterances[1].phone_count': runs past array 'phone_indices'");
  EXPECT_EQ(Refusal(WithHeader(bytes, [](nlohmann::json& h) { h["utterances"][0]["via_point_count"] = 7; })),
            "header field 'utterances[1].via_point_count': runs past array 'via_times'");
  EXPECT_EQ(Refusal(WithHeader(bytes, [](nlohmann::json& h) { h["utterances"][0]["phone_count"] = 3; })),
            "array 'phone_indices': has shape [8], expected [7]");
  // An array whose shape claims more than the file, with a byte count to match.
  EXPECT_EQ(Refusal(WithHeader(bytes,
                               [](nlohmann::json& h) {
                                 h["arrays"][6]["shape"] = {4294967295u};
                                 h["arrays"][6]["bytes"] = std::uint64_t{4} * 4294967295u;
                               })),
            "array 'via_times': its shape [4294967295] of f32 needs 1.718e+10 bytes, more than the whole array "
            "section (" + std::to_string(bytes.size() - 36 - ReadU64(bytes, 24)) + " bytes)");
  // An empty output map that claims 4·10⁹ rows (found by the fuzzer: a loop over nothing).
  CodexContents c = SampleCodex().contents();
  c.channels.output_map.resize(0, 0);
  c.channels.output_offset.resize(0);
  c.channels.neutral_markers.resize(0);
  c.channels.basis = ChannelBasis::kMarkers;
  c.channels.marker_names = {};
  const Bytes markers = EncodeCodex(Codex::FromContents(c));
  EXPECT_EQ(HeaderOf(markers)["arrays"][0]["shape"], nlohmann::json({0, 0}));
  EXPECT_EQ(Refusal(WithHeader(markers, [](nlohmann::json& h) { h["arrays"][0]["shape"] = {4294967295u, 0}; })),
            "array 'output_map': is not a matrix, or an empty one that is not 0 × 0");
}

TEST(CodexFileTest, ImpossibleContentsWithAGoodCrcAreRefused) {
  const Bytes bytes = EncodeCodex(SampleCodex());
  Bytes bad = bytes;
  const std::size_t index = ArrayAt(bytes, "phone_indices");
  EXPECT_EQ(bad[index], 0);  // "pau"
  bad[index] = 9;
  FixCrc(bad);
  EXPECT_EQ(Refusal(bad), "array 'phone_indices': utterance en_0001: phone index 9 is outside the phone set of 4");
  // A via-point time set to NaN.
  bad = bytes;
  const std::size_t via_time = ArrayAt(bytes, "via_times");
  for (int i = 0; i < 4; ++i) bad[via_time + 4 + i] = 0xFF;
  FixCrc(bad);
  EXPECT_EQ(Refusal(bad), "array 'via_times': utterance en_0001: a via-point time is not a finite number");
  // Via times out of order pass the reader and are refused by Codex::FromContents.
  bad = bytes;
  std::memcpy(&bad[via_time + 8], &bad[via_time + 4], 4);
  FixCrc(bad);
  EXPECT_NE(Refusal(bad).find("utterance en_0001: via-point times are not strictly increasing"), std::string::npos);
  // A float32 time finer than its origin can hold: 1e-9 s after 1000 s.
  bad = bytes;
  const float fine = 1e-9f;
  std::memcpy(&bad[via_time + 4], &fine, 4);
  FixCrc(bad);
  EXPECT_NE(Refusal(bad).find("array 'via_times': utterance en_0001: a via-point time"), std::string::npos);
  EXPECT_NE(Refusal(bad).find("is finer than its origin"), std::string::npos);
}

TEST(CodexFileTest, WhatTheEncoderWouldWriteDifferentlyIsRefused) {
  const Bytes bytes = EncodeCodex(SampleCodex());
  EXPECT_EQ(Refusal(WithHeader(bytes, [](nlohmann::json& h) { h["channels"]["colour"] = "red"; })),
            "header field 'channels.colour': is not a field of a format-2 codex file");
  EXPECT_EQ(Refusal(WithHeader(bytes, [](nlohmann::json& h) { h["utterances"][1]["speaker"] = "x"; })),
            "header field 'utterances[1].speaker': is not a field of a format-2 codex file");
  EXPECT_EQ(Refusal(WithHeader(bytes, [](nlohmann::json& h) { h["channels"]["rate_hz"] = 60; })),
            "header field 'channels.rate_hz': is the integer 60, expected a float64 number (with a decimal point)");
  EXPECT_EQ(Refusal(WithHeader(bytes, [](nlohmann::json& h) { h["format"] = "viaface codec"; })),
            "header field 'format': is not 'viaface codex'");
  EXPECT_EQ(Refusal(WithHeader(bytes, [](nlohmann::json& h) { h["provenance"]["corpus_seed"] = -7; })),
            "header field 'provenance.corpus_seed': is the integer -7, expected an integer in [0, 18446744073709551615]");
  // A JSON header with a space in it.
  const Bytes padded = WithHeaderText(bytes, "{ " + HeaderOf(bytes).dump().substr(1));
  EXPECT_NE(Refusal(padded).find("byte offset 33: the JSON header is not in the form viaface writes"),
            std::string::npos);
}

TEST(CodexFileTest, FilesAreWrittenAtomicallyAndReadBack) {
  const auto dir = viaface::testing::ScratchDir("codex-file");
  const auto path = dir / "sample.codex";
  const Codex codex = SampleCodex();
  WriteCodexFile(path, codex);
  EXPECT_EQ(std::filesystem::file_size(path), EncodeCodex(codex).size());
  EXPECT_EQ(EncodeCodex(ReadCodexFile(path)), EncodeCodex(codex));
  EXPECT_THROW(WriteCodexFile(dir / "missing" / "x.codex", codex), InputError);
  EXPECT_THROW(ReadCodexFile(dir / "absent.codex"), InputError);
  // Nothing but the file itself is left in the folder (no temporaries).
  int entries = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 1);
  {
    std::ofstream text(dir / "text.codex");
    text << "hello";
  }
  try {
    ReadCodexFile(dir / "text.codex");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not a viaface codex file"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(CodexFileTest, JsonDumpParsesAndHoldsTheCounts) {
  const Codex codex = SampleCodex();
  const nlohmann::json plain = nlohmann::json::parse(CodexToJson(codex, false));
  EXPECT_EQ(plain["format"], "viaface codex");
  EXPECT_EQ(plain["version"], kCodexJsonVersion);
  EXPECT_EQ(plain["counts"]["phones"], 4);
  EXPECT_EQ(plain["counts"]["utterances"], 2);
  EXPECT_EQ(plain["counts"]["tokens"], 8);
  EXPECT_EQ(plain["counts"]["triphones"], codex.triphone_count());
  EXPECT_EQ(plain["counts"]["via_points"], 10);
  EXPECT_EQ(plain["provenance"]["corpus_kind"], "simulated");
  EXPECT_EQ(plain["provenance"]["corpus_seed"], 1926);
  EXPECT_EQ(plain["channels"]["basis"], "coefficients");
  EXPECT_EQ(plain["channels"]["output_map"].size(), 6u);
  EXPECT_EQ(plain["phones"][3]["phone"], "N");
  EXPECT_EQ(plain["phones"][3]["class"], "dorsal");
  EXPECT_EQ(plain["utterances"][1]["phones"].size(), 4u);
  EXPECT_EQ(plain["utterances"][0]["via_points"]["times_s"].size(), 6u);
  EXPECT_EQ(plain["head_motion"]["frames"], 5);
  EXPECT_FALSE(plain.contains("tokens"));
  const nlohmann::json full = nlohmann::json::parse(CodexToJson(codex, true));
  ASSERT_EQ(full["tokens"].size(), 8u);
  EXPECT_EQ(full["tokens"][0]["triphone"], nlohmann::json({"#", "pau", "b"}));
  EXPECT_EQ(full["tokens"][0]["via_points"]["u"].front(), 0.0);
  EXPECT_EQ(full["tokens"][1]["via_points"]["u"].front(), -1.0);
  EXPECT_EQ(full["tokens"][1]["via_points"]["u"].back(), 2.0);
}

}  // namespace
}  // namespace viaface::codex
