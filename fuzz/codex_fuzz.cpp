// libFuzzer target for the .codex decoder (codex::DecodeCodex): any bytes give a codex or an
// InputError, never a crash or another exception. Each input is decoded twice: as given, and
// with its size field and last four bytes set to the file's real size and the CRC-32 of the
// rest, so that the fuzzer reaches the section parser and Codex::FromContents without forging
// them. An accepted file must re-encode to exactly its own bytes (the decoder refuses anything
// non-canonical), and every token, the description and the JSON dump must be computable.
//
// With VIAFACE_FUZZ_WRITE_SEEDS=DIR in the environment the target first writes seed files into
// DIR (tools/fuzz.sh runs it that way with -runs=0), since a codex is too structured for the
// fuzzer to find from nothing.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <span>
#include <string>
#include <vector>

#include "viaface/base/checksum.h"
#include "viaface/base/error.h"
#include "viaface/codex/codex_file.h"

namespace {

using namespace viaface::codex;

void DecodeAndCheck(std::span<const std::uint8_t> bytes) {
  try {
    const Codex codex = DecodeCodex(bytes, "fuzz.codex");
    const std::vector<std::uint8_t> again = EncodeCodex(codex);
    if (!std::equal(again.begin(), again.end(), bytes.begin(), bytes.end())) __builtin_trap();
    for (const CodexToken& token : codex.tokens()) {
      const ViaPointArrays via = codex.NormalisedTokenViaPoints(token);
      if (via.via_point_count() < 2 || via.channel_count() != codex.channel_count()) __builtin_trap();
      for (int i = 1; i < via.via_point_count(); ++i) {
        if (!(via.times[i] > via.times[i - 1])) __builtin_trap();
      }
      (void)codex.TokenPhoneDurations(token);
    }
    (void)DescribeCodex(codex);
    (void)CodexToJson(codex, true);
  } catch (const viaface::InputError&) {
    // Expected for malformed input.
  }
}

Codex SeedCodex(int channels, bool head_motion) {
  CodexContents c;
  c.phones = {"pau", "b", "aa", "N"};
  c.channels.basis = channels == 3 ? ChannelBasis::kMarkers : ChannelBasis::kFaceCoefficients;
  c.channels.model_name = "seed";
  for (int k = 0; k < channels; ++k) c.channels.channel_names.push_back("c" + std::to_string(k + 1));
  c.channels.marker_names = {"LIP_LOWER"};
  if (channels != 3) {
    c.channels.output_map = Eigen::MatrixXd::Constant(3, channels, 0.5);
    c.channels.output_offset = Eigen::Vector3d(0, -30, 90);
  }
  c.channels.neutral_markers = Eigen::Vector3d(0, -31, 91);
  CodexUtterance u;
  u.id = "u1";
  u.text = "seed";
  u.phones = {{0, 10.0, 10.1}, {1, 10.1, 10.25}, {2, 10.25, 10.5}, {3, 10.5, 10.6}, {0, 10.6, 10.8}};
  u.via.times = {10.0, 10.2, 10.4, 10.8};
  u.via.positions = Eigen::MatrixXd::Random(4, channels);
  c.utterances.push_back(u);
  u.id = "u2";
  u.phones = {{0, 0.0, 0.2}, {2, 0.2, 0.4}};
  u.via.times = {0.0, 0.1, 0.4};
  u.via.positions = Eigen::MatrixXd::Random(3, channels);
  c.utterances.push_back(u);
  if (head_motion) c.head_motion.pose = Eigen::MatrixXd::Random(3, 6);
  c.provenance.corpus_kind = "simulated";
  c.provenance.corpus_seed = 7;
  return Codex::FromContents(std::move(c));
}

void WriteSeeds(const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  int n = 0;
  for (const Codex& codex : {SeedCodex(3, false), SeedCodex(2, true)}) {
    const std::vector<std::uint8_t> bytes = EncodeCodex(codex);
    std::ofstream out(dir / ("seed" + std::to_string(++n) + ".codex"), std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (const char* dir = std::getenv("VIAFACE_FUZZ_WRITE_SEEDS"); dir != nullptr && *dir != '\0') WriteSeeds(dir);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
  DecodeAndCheck(bytes);
  if (size >= 24) {
    std::vector<std::uint8_t> fixed(bytes.begin(), bytes.end());
    for (int i = 0; i < 8; ++i) fixed[12 + i] = static_cast<std::uint8_t>(static_cast<std::uint64_t>(size) >> (8 * i));
    const std::uint32_t crc = Crc32(std::span(fixed).first(size - 4));
    for (int i = 0; i < 4; ++i) fixed[size - 4 + i] = static_cast<std::uint8_t>(crc >> (8 * i));
    DecodeAndCheck(fixed);
  }
  return 0;
}
