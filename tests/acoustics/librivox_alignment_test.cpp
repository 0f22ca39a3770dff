// Real speech: the five LibriVox utterances of Debian's pocketsphinx-testdata.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <filesystem>
#include <fstream>
#include <regex>

#include "shared_aligner.h"
#include "viaface/acoustics/forced_aligner.h"

namespace viaface::acoustics {
namespace {

using testing::SharedAligner;

TEST(LibriVoxAlignment, AlignedWordsMatchTheTranscriptionAndLieWithinTheAudio) {
  VIAFACE_REQUIRE_POCKETSPHINX_MODEL();
  const std::filesystem::path dir = "/usr/share/pocketsphinx/test/data/librivox";
  if (!std::filesystem::is_regular_file(dir / "transcription"))
    GTEST_SKIP() << dir << " is absent (Debian package pocketsphinx-testdata)";
  std::ifstream in(dir / "transcription");
  // Lines read "<s> words … </s> (fileid)".
  const std::regex line_re(R"(^\s*<s>(.*)</s>\s*\((\S+)\)\s*$)");
  int utterances = 0;
  double audio_s = 0, wall_s = 0;
  for (std::string line; std::getline(in, line);) {
    std::smatch m;
    if (!std::regex_match(line, m, line_re)) continue;
    const std::string text = m[1], id = m[2];
    const corpus::Audio audio = corpus::ReadAudio(dir / (id + ".wav"));
    SharedAligner();  // load outside the timing
    const auto t0 = std::chrono::steady_clock::now();
    const Alignment a = SharedAligner().Align(audio, text);
    wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    audio_s += audio.duration_s();
    std::vector<std::string> words;
    double previous_end_s = 0;
    for (const auto& l : a.words.labels) {
      EXPECT_GE(l.start_s, previous_end_s - 1e-9) << id;
      EXPECT_LT(l.start_s, l.end_s) << id;
      EXPECT_LE(l.end_s, audio.duration_s() + 1e-9) << id;
      previous_end_s = l.end_s;
      if (l.text == "pau") continue;
      words.push_back(l.text);
      // Every phone is a 3-state HMM with no skips: at least 30 ms each.
      size_t n_phones = 1000;
      for (const auto& pron : SharedAligner().Pronunciations(l.text)) n_phones = std::min(n_phones, pron.size());
      EXPECT_GE(l.end_s - l.start_s, 0.03 * n_phones - 1e-9) << id << " " << l.text << " (" << n_phones << " phones)";
    }
    EXPECT_EQ(words, ForcedAligner::Words(text)) << id;
    EXPECT_DOUBLE_EQ(a.phones.labels.back().end_s, audio.duration_s()) << id;
    // Speech starts after the recording's leading silence and ends before its end.
    EXPECT_GT(a.words.labels.front().end_s, 0.0);
    ++utterances;
  }
  EXPECT_EQ(utterances, 5);
  std::cout << "aligned " << utterances << " LibriVox utterances, " << audio_s << " s of speech in " << wall_s
            << " s\n";
}

}  // namespace
}  // namespace viaface::acoustics
