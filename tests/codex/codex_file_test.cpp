// The .codex file: round trip (contents within float32 precision, re-encoding byte-identical),
// the documented layout (docs/codex.md), every truncation and every flipped byte refused with
// an InputError at a byte offset, a newer version, counts larger than the file, file I/O, and
// the JSON dump.
#include "viaface/codex/codex_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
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
void PutU32(Bytes& b, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void FixCrc(Bytes& b) { PutU32(b, b.size() - 4, base::Crc32(std::span(b).first(b.size() - 4))); }

/// The decoder must refuse `bytes` with an InputError at a byte offset; returns the message.
std::string Refusal(const Bytes& bytes) {
  try {
    DecodeCodex(bytes, "t.codex");
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "t.codex");
    return e.what();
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

TEST(CodexFileTest, HeaderAndSectionsHaveTheDocumentedLayout) {
  const Bytes bytes = EncodeCodex(SampleCodex());
  ASSERT_GT(bytes.size(), 40u);
  EXPECT_EQ(std::string(bytes.begin(), bytes.begin() + 8), "VIAFCODX");
  EXPECT_EQ(ReadU32(bytes, 8), 1u);
  std::uint64_t size = 0;
  for (int i = 0; i < 8; ++i) size |= static_cast<std::uint64_t>(bytes[12 + i]) << (8 * i);
  EXPECT_EQ(size, bytes.size());
  // Sections in order, each a tag and a u32 length, ending at the CRC.
  std::size_t at = 20;
  for (const char* tag : {"PHON", "CHAN", "PROV", "UTTS", "HEAD"}) {
    ASSERT_LT(at + 8, bytes.size());
    EXPECT_EQ(std::string(bytes.begin() + at, bytes.begin() + at + 4), tag);
    at += 8 + ReadU32(bytes, at + 4);
  }
  EXPECT_EQ(at, bytes.size() - 4);
  EXPECT_EQ(ReadU32(bytes, at), base::Crc32(std::span(bytes).first(at)));
  // PHON: u32 count 4, then u32-length strings "pau" "b" "aa" "N".
  const Bytes phon = {4, 0, 0, 0, 3, 0, 0, 0, 'p', 'a', 'u', 1, 0, 0, 0, 'b', 2, 0, 0, 0, 'a', 'a', 1, 0, 0, 0, 'N'};
  EXPECT_EQ(ReadU32(bytes, 24), phon.size());
  EXPECT_EQ(Bytes(bytes.begin() + 28, bytes.begin() + 28 + phon.size()), phon);
  // CHAN opens with the basis byte (1: coefficients) and the model name.
  const std::size_t chan = 28 + phon.size();
  EXPECT_EQ(std::string(bytes.begin() + chan, bytes.begin() + chan + 4), "CHAN");
  EXPECT_EQ(bytes[chan + 8], 1);
  EXPECT_EQ(ReadU32(bytes, chan + 9), 7u);
  EXPECT_EQ(std::string(bytes.begin() + chan + 13, bytes.begin() + chan + 20), "builtin");
}

TEST(CodexFileTest, EveryTruncationIsACleanInputError) {
  const Bytes bytes = EncodeCodex(SampleCodex());
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    const std::string message = Refusal(Bytes(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(n)));
    EXPECT_NE(message.find("byte "), std::string::npos) << n << ": " << message;
    if (n >= 20) {
      EXPECT_NE(message.find("truncated"), std::string::npos) << n << ": " << message;
    }
  }
}

TEST(CodexFileTest, EveryFlippedByteIsRefusedAndPastTheHeaderByTheCrc) {
  const Bytes bytes = EncodeCodex(SampleCodex());
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    Bytes bad = bytes;
    bad[i] ^= 0x20;
    const std::string message = Refusal(bad);
    if (i < 8) {
      EXPECT_NE(message.find("magic"), std::string::npos) << i << ": " << message;
    } else if (i >= 20) {
      EXPECT_NE(message.find("CRC-32 mismatch"), std::string::npos) << i << ": " << message;
    }
  }
}

TEST(CodexFileTest, ANewerVersionIsRefusedNamingBothVersions) {
  Bytes bytes = EncodeCodex(SampleCodex());
  PutU32(bytes, 8, 2);
  FixCrc(bytes);
  const std::string message = Refusal(bytes);
  EXPECT_NE(message.find("byte 8"), std::string::npos) << message;
  EXPECT_NE(message.find("version 2 is newer"), std::string::npos) << message;
  EXPECT_NE(message.find("version 1"), std::string::npos) << message;
  PutU32(bytes, 8, 0);
  FixCrc(bytes);
  EXPECT_NE(Refusal(bytes).find("version 0"), std::string::npos);
}

TEST(CodexFileTest, CountsLargerThanTheBytesLeftAreRefusedBeforeAllocating) {
  const Bytes bytes = EncodeCodex(SampleCodex());
  // The phone count (first field of PHON, byte 28) and the utterance count (first of UTTS).
  std::size_t utts = 20;
  for (int s = 0; s < 3; ++s) utts += 8 + ReadU32(bytes, utts + 4);
  ASSERT_EQ(std::string(bytes.begin() + utts, bytes.begin() + utts + 4), "UTTS");
  for (std::size_t at : {std::size_t{28}, utts + 8}) {
    Bytes bad = bytes;
    PutU32(bad, at, 0xFFFFFFFFu);
    FixCrc(bad);
    const std::string message = Refusal(bad);
    EXPECT_NE(message.find("byte " + std::to_string(at) + ":"), std::string::npos) << message;
    EXPECT_NE(message.find("4294967295"), std::string::npos) << message;
  }
  // An empty output map that claims 4·10⁹ rows (found by the fuzzer: a loop over nothing).
  {
    CodexContents c = SampleCodex().contents();
    c.channels.output_map.resize(0, 0);
    c.channels.output_offset.resize(0);
    c.channels.neutral_markers.resize(0);
    c.channels.basis = ChannelBasis::kMarkers;
    c.channels.marker_names = {};
    Bytes markers = EncodeCodex(Codex::FromContents(c));
    // CHAN: basis u8, model name, fingerprint, channel names, marker names, then the map.
    std::size_t map = 28 + ReadU32(markers, 24) + 8 + 1;
    map += 4 + c.channels.model_name.size() + 4 + c.channels.model_fingerprint.size();
    map += 4;
    for (const std::string& n : c.channels.channel_names) map += 4 + n.size();
    map += 4;
    ASSERT_EQ(ReadU32(markers, map), 0u);
    ASSERT_EQ(ReadU32(markers, map + 4), 0u);
    PutU32(markers, map, 0xFFFFFFFFu);
    FixCrc(markers);
    EXPECT_NE(Refusal(markers).find("byte " + std::to_string(map) + ": output map is 4294967295 x 0"),
              std::string::npos)
        << Refusal(markers);
  }
  // A section length past the CRC.
  Bytes bad = bytes;
  PutU32(bad, 24, 1u << 30);
  FixCrc(bad);
  EXPECT_NE(Refusal(bad).find("byte 24: section PHON claims"), std::string::npos);
}

TEST(CodexFileTest, ImpossibleContentsWithAGoodCrcAreRefused) {
  const Codex codex = SampleCodex();
  Bytes bytes = EncodeCodex(codex);
  // The first phone index of the first utterance: after UTTS's count, id, text and origin.
  std::size_t at = 20;
  for (int s = 0; s < 3; ++s) at += 8 + ReadU32(bytes, at + 4);
  at += 8 + 4;
  const CodexUtterance& u = codex.utterances()[0];
  at += 4 + u.id.size() + 4 + u.text.size() + 8 + 4;
  EXPECT_EQ(bytes[at], 0);  // "pau"
  Bytes bad = bytes;
  bad[at] = 9;
  FixCrc(bad);
  const std::string message = Refusal(bad);
  EXPECT_NE(message.find("byte " + std::to_string(at) + ": utterance en_0001: phone index 9"), std::string::npos)
      << message;
  // A via-point time set to NaN.
  bad = bytes;
  const std::size_t via_time = at + 6 * u.phones.size() + 4;
  for (int i = 0; i < 4; ++i) bad[via_time + i] = 0xFF;
  FixCrc(bad);
  EXPECT_NE(Refusal(bad).find("not a finite number"), std::string::npos);
  // Via times out of order pass the reader and are refused by Codex::FromContents.
  bad = bytes;
  std::memcpy(&bad[via_time + 8], &bad[via_time + 4], 4);
  FixCrc(bad);
  EXPECT_NE(Refusal(bad).find("utterance en_0001: via-point times are not strictly increasing"), std::string::npos);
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
    EXPECT_NE(std::string(e.what()).find("not a codex file"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(CodexFileTest, JsonDumpParsesAndHoldsTheCounts) {
  const Codex codex = SampleCodex();
  const nlohmann::json plain = nlohmann::json::parse(CodexToJson(codex, false));
  EXPECT_EQ(plain["format"], "viaface codex");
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
