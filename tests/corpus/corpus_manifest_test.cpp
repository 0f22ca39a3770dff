#include "viaface/corpus/corpus_manifest.h"

#include <gtest/gtest.h>

#include <fstream>

#include "corpus_test_fixture.h"
#include "test_assets.h"
#include "viaface/base/error.h"

namespace viaface::corpus {
namespace {

using viaface::testing::DefaultUtterance;
using viaface::testing::FixtureManifest;
using viaface::testing::ScratchDir;
using viaface::testing::WriteFixtureCorpus;

void WriteText(const std::filesystem::path& path, const std::string& text) { std::ofstream(path) << text; }

TEST(CorpusManifest, WriteThenReadRoundTripsEveryField) {
  const auto dir = ScratchDir("manifest-roundtrip");
  CorpusManifest manifest = FixtureManifest();
  manifest.units = "cm";
  manifest.provenance.source = "session 3";
  manifest.utterances.push_back({"a", "Hello there.", {"m/a.c3d", "w/a.wav", "l/a.TextGrid"}});
  manifest.utterances.push_back({"b", "", {"m/b.csv", "", ""}});
  WriteCorpusManifest(dir, manifest);
  const CorpusManifest back = ReadCorpusManifest(dir / kCorpusManifestName);
  EXPECT_EQ(back.speaker, "test");
  EXPECT_EQ(back.language, "en");
  EXPECT_EQ(back.units, "cm");
  EXPECT_EQ(back.marker_rate_hz, 60);
  EXPECT_EQ(back.audio_rate_hz, 16000);
  ASSERT_EQ(back.markers.size(), 7u);
  EXPECT_EQ(back.markers[4].name, "HEAD_L");
  EXPECT_EQ(back.markers[4].role, MarkerRole::kHead);
  EXPECT_EQ(back.markers[0].role, MarkerRole::kFace);
  EXPECT_EQ(back.provenance.kind, ProvenanceKind::kSimulated);
  EXPECT_EQ(back.provenance.generator, "corpus_test");
  EXPECT_EQ(back.provenance.seed, std::optional<std::uint64_t>(7));
  EXPECT_EQ(back.provenance.source, "session 3");
  ASSERT_EQ(back.utterances.size(), 2u);
  EXPECT_EQ(back.utterances[0].text, "Hello there.");
  EXPECT_EQ(back.utterances[0].files.labels, "l/a.TextGrid");
  EXPECT_TRUE(back.utterances[1].files.audio.empty());
  // No temporary left beside the manifest.
  int entries = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) entries += entry.is_regular_file();
  EXPECT_EQ(entries, 1);
}

TEST(CorpusManifest, MalformedManifestsAreInputErrorsNamingTheFileAndPlace) {
  const auto dir = ScratchDir("manifest-bad");
  const auto path = dir / kCorpusManifestName;
  auto message = [&](const std::string& text) -> std::string {
    WriteText(path, text);
    try {
      ReadCorpusManifest(path);
    } catch (const InputError& error) {
      EXPECT_EQ(error.file(), path.string());
      return error.what();
    }
    ADD_FAILURE() << "no error for " << text;
    return "";
  };
  EXPECT_NE(message("{\"format\": \"viaface-corpus\", ").find("line 1, column 30"), std::string::npos);
  EXPECT_NE(message("{\"format\": \"other\", \"version\": 1}").find("format"), std::string::npos);
  EXPECT_NE(message("{\"format\": \"viaface-corpus\", \"version\": 2}").find("version"), std::string::npos);
  const std::string head = R"({"format": "viaface-corpus", "version": 1, "speaker": "s", "language": "en",
      "marker_rate_hz": 60, "audio_rate_hz": 16000, "provenance": {"kind": "recorded"}, )";
  EXPECT_NE(message(head + R"("markers": [{"name": "A", "role": "nose"}], "utterances": []})").find("markers[0]: role 'nose'"),
            std::string::npos);
  EXPECT_NE(message(head + R"("markers": [], "utterances": [{"id": "x"}, {"id": "x"}]})").find("utterances[1]: duplicate"),
            std::string::npos);
  EXPECT_NE(message(head + R"("markers": [], "utterances": [{"text": "no id"}]})").find("missing field 'id'"), std::string::npos);
  EXPECT_NE(message(R"({"format": "viaface-corpus", "version": 1, "speaker": "s", "language": "en", "marker_rate_hz": 60,
      "audio_rate_hz": 16000, "markers": [], "utterances": [], "provenance": {"kind": "guessed"}})").find("guessed"),
            std::string::npos);
}

TEST(CorpusManifest, LoadCorpusResolvesFilesAndLoadsOneUtteranceOnRequest) {
  const auto dir = ScratchDir("manifest-load");
  auto u1 = DefaultUtterance("u01"), u2 = DefaultUtterance("u02");
  // The marker file does not say which markers are head markers: the manifest does.
  for (auto& info : u2.track.markers) info.role = MarkerRole::kFace;
  WriteFixtureCorpus(dir, {u1, u2});
  const Corpus corpus = LoadCorpus(dir);
  ASSERT_EQ(corpus.utterance_count(), 2);
  EXPECT_EQ(corpus.IndexOf("u02"), 1);
  EXPECT_EQ(corpus.IndexOf("nope"), -1);
  EXPECT_EQ(*corpus.AudioPath(1), dir / "audio" / "u02.wav");
  const Utterance u = corpus.LoadUtterance(1);
  ASSERT_TRUE(u.markers && u.audio && u.labels);
  EXPECT_EQ(u.markers->frame_count(), 60);
  EXPECT_EQ(u.markers->IndicesWithRole(MarkerRole::kHead).size(), 3u);
  EXPECT_NEAR((u.markers->Position(10, 0) - u2.track.Position(10, 0)).norm(), 0.0, 1e-3);
  EXPECT_EQ(u.audio->rate_hz, 16000);
  ASSERT_NE(u.labels->Find("phones"), nullptr);
  EXPECT_EQ(u.labels->Find("phones")->labels.size(), 5u);
  UtteranceLoadOptions only_labels;
  only_labels.markers = only_labels.audio = false;
  const Utterance light = corpus.LoadUtterance(0, only_labels);
  EXPECT_FALSE(light.markers);
  EXPECT_FALSE(light.audio);
  EXPECT_TRUE(light.labels);
}

TEST(CorpusManifest, MissingFolderOrManifestIsAnInputError) {
  const auto dir = ScratchDir("manifest-missing");
  EXPECT_THROW(LoadCorpus(dir / "absent"), InputError);
  try {
    LoadCorpus(dir);
    FAIL();
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("corpus.json"), std::string::npos);
  }
}

}  // namespace
}  // namespace viaface::corpus
