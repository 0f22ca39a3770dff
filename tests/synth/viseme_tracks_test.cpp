#include "viaface/synth/viseme_tracks.h"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "error_of.h"
#include "viaface/frontend/flite_speech.h"
#include "viaface/frontend/viseme_tables.h"

namespace viaface::synth {
namespace {

using frontend::PhoneSegment;
using viaface::testing::ErrorOf;

// "pau b aa t pau": b 0.10–0.18, aa 0.18–0.40, t 0.40–0.48, on a 0.60 s clock.
std::vector<PhoneSegment> Bot() {
  return {{"pau", 0.0, 0.10}, {"b", 0.10, 0.18}, {"aa", 0.18, 0.40}, {"t", 0.40, 0.48}, {"pau", 0.48, 0.60}};
}

/// A 100 fps motion with the two lip markers `aperture(t)` mm apart (vertically).
template <class Aperture>
FaceMotion MotionOf(std::vector<PhoneSegment> phones, std::string language, double duration_s, Aperture aperture) {
  FaceMotion motion;
  motion.fps = 100;
  motion.marker_names = {"LIP_UPPER", "LIP_LOWER"};
  const int frames = static_cast<int>(std::lround(duration_s * motion.fps));
  motion.face_markers = Eigen::MatrixXd::Zero(frames, 6);
  for (int f = 0; f < frames; ++f) {
    motion.face_markers(f, 1) = 5;
    motion.face_markers(f, 4) = 5 - aperture(f / motion.fps);
  }
  motion.phones = std::move(phones);
  motion.language = std::move(language);
  return motion;
}

FaceMotion StillLips(std::vector<PhoneSegment> phones, std::string language, double duration_s) {
  return MotionOf(std::move(phones), std::move(language), duration_s, [](double) { return 4.0; });
}

int Column(std::string_view name) {
  const auto& names = frontend::OculusVisemeNames();
  return static_cast<int>(std::find(names.begin(), names.end(), name) - names.begin());
}

int Dominant(const Eigen::MatrixXd& weights, int frame) {
  Eigen::Index best;
  weights.row(frame).maxCoeff(&best);
  return static_cast<int>(best);
}

TEST(VisemeTracks, AzureEventsGiveSapiIdsAtEachPhonesStart) {
  const nlohmann::json events = nlohmann::json::parse(FormatAzureVisemes(Bot(), "en"));
  ASSERT_EQ(events.size(), 5u);
  const std::vector<int> ids = {0, 21, 2, 19, 0}, offsets_ms = {0, 100, 180, 400, 480};
  for (size_t i = 0; i < ids.size(); ++i) {
    EXPECT_EQ(events[i]["visemeId"], ids[i]);
    EXPECT_EQ(events[i]["audioOffsetMs"], offsets_ms[i]);
    EXPECT_EQ(events[i]["audioOffset"], offsets_ms[i] * 10000LL);  // 100-ns ticks
  }
  EXPECT_EQ(FormatAzureVisemes({}, "en"), "[]\n");
}

TEST(VisemeTracks, PollySpeechMarksAreJsonLinesAsPollyWritesThem) {
  EXPECT_EQ(FormatPollySpeechMarks(Bot(), {}, "en"),
            "{\"time\":0,\"type\":\"viseme\",\"value\":\"sil\"}\n"
            "{\"time\":100,\"type\":\"viseme\",\"value\":\"p\"}\n"
            "{\"time\":180,\"type\":\"viseme\",\"value\":\"a\"}\n"
            "{\"time\":400,\"type\":\"viseme\",\"value\":\"t\"}\n"
            "{\"time\":480,\"type\":\"viseme\",\"value\":\"sil\"}\n");
}

TEST(VisemeTracks, PollyWordMarksComeFirstWithByteOffsetsIntoTheJoinedWords) {
  std::vector<PhoneSegment> phones = Bot();
  phones.insert(phones.end() - 1, {{"b", 0.48, 0.52}, {"iy", 0.52, 0.58}});
  phones.back() = {"pau", 0.58, 0.70};
  const std::string marks = FormatPollySpeechMarks(phones, {{"bot", 0.10, 0.48}, {"bé", 0.48, 0.58}}, "en");
  std::istringstream lines(marks);
  std::string line;
  std::vector<nlohmann::json> parsed;
  while (std::getline(lines, line)) parsed.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(parsed.size(), 9u);
  EXPECT_EQ(parsed[1].dump(), R"({"end":3,"start":0,"time":100,"type":"word","value":"bot"})");
  EXPECT_EQ(parsed[2]["value"], "p");
  EXPECT_EQ(parsed[5]["type"], "word");
  EXPECT_EQ(parsed[5]["start"], 4);
  EXPECT_EQ(parsed[5]["end"], 7);  // "bé" is three bytes
  EXPECT_NE(marks.find("{\"time\":100,\"type\":\"word\",\"start\":0,\"end\":3,\"value\":\"bot\"}\n"), std::string::npos);
}

TEST(VisemeTracks, OculusWeightsAreDistributionsWhoseDominantVisemeIsThePhones) {
  const FaceMotion motion = StillLips(Bot(), "en", 0.60);
  const Eigen::MatrixXd weights = OculusVisemeWeights(motion);
  ASSERT_EQ(weights.rows(), 60);
  ASSERT_EQ(weights.cols(), 15);
  EXPECT_GE(weights.minCoeff(), 0.0);
  EXPECT_LE(weights.maxCoeff(), 1.0);
  for (int f = 0; f < weights.rows(); ++f) EXPECT_NEAR(weights.row(f).sum(), 1.0, 1e-12) << f;
  EXPECT_EQ(Dominant(weights, 14), Column("PP"));  // b's centre, 0.14 s
  EXPECT_EQ(Dominant(weights, 29), Column("aa"));
  EXPECT_EQ(Dominant(weights, 44), Column("DD"));
  EXPECT_EQ(Dominant(weights, 2), Column("sil"));
  // Coarticulation: aa already rising inside b, b still there inside aa.
  EXPECT_GT(weights(16, Column("aa")), 0.0);
  EXPECT_LT(weights(16, Column("aa")), weights(17, Column("aa")));
  EXPECT_GT(weights(19, Column("PP")), 0.0);
}

TEST(VisemeTracks, PpAndAaWeightsFollowTheLipsTheMotionShows) {
  // Agreeing lips: closed at b, open at aa. Disagreeing: the other way round.
  const auto agree = [](double t) { return t >= 0.10 && t < 0.18 ? 0.0 : t >= 0.18 && t < 0.40 ? 12.0 : 3.0; };
  const auto disagree = [](double t) { return t >= 0.10 && t < 0.18 ? 12.0 : t >= 0.18 && t < 0.40 ? 0.0 : 3.0; };
  const Eigen::MatrixXd good = OculusVisemeWeights(MotionOf(Bot(), "en", 0.60, agree));
  const Eigen::MatrixXd bad = OculusVisemeWeights(MotionOf(Bot(), "en", 0.60, disagree));
  const Eigen::MatrixXd still = OculusVisemeWeights(StillLips(Bot(), "en", 0.60));
  const int pp = Column("PP"), aa = Column("aa"), sil = Column("sil");
  EXPECT_NEAR(good(14, pp), still(14, pp), 1e-12);  // closed lips keep PP whole
  EXPECT_NEAR(bad(14, pp), 0.3 * still(14, pp), 1e-12);
  EXPECT_NEAR(good(29, aa), still(29, aa), 1e-12);
  EXPECT_NEAR(bad(29, aa), 0.3 * still(29, aa), 1e-12);
  EXPECT_GT(bad(29, sil), still(29, sil));  // what aa lost went to the rest shape
  for (const Eigen::MatrixXd* w : {&good, &bad}) {
    EXPECT_GE(w->minCoeff(), 0.0);
    EXPECT_LE(w->maxCoeff(), 1.0);
    EXPECT_NEAR(w->rowwise().sum().minCoeff(), 1.0, 1e-12);
    EXPECT_NEAR(w->rowwise().sum().maxCoeff(), 1.0, 1e-12);
  }
}

TEST(VisemeTracks, LipApertureIsTheInnerLipDistanceWithGapsAndMissingMarkersAsNaN) {
  FaceMotion motion = MotionOf(Bot(), "en", 0.10, [](double t) { return 10 * t; });
  motion.face_markers(3, 4) = std::nan("");
  const Eigen::VectorXd aperture = LipAperture_mm(motion);
  EXPECT_NEAR(aperture(5), 0.5, 1e-12);
  EXPECT_TRUE(std::isnan(aperture(3)));
  motion.marker_names = {"CHIN", "LIP_LOWER"};
  EXPECT_TRUE(LipAperture_mm(motion).array().isNaN().all());
  EXPECT_NO_THROW(OculusVisemeWeights(motion));  // no lips: no evidence, still weights
}

TEST(VisemeTracks, OculusCsvHasTheHeaderAndOneLineAFrame) {
  const FaceMotion motion = StillLips(Bot(), "en", 0.60);
  const Eigen::MatrixXd weights = OculusVisemeWeights(motion);
  std::istringstream csv(FormatOculusCsv(motion, weights));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "time_s,sil,PP,FF,TH,DD,kk,CH,SS,nn,RR,aa,E,I,O,U");
  int frame = 0;
  while (std::getline(csv, line)) {
    std::istringstream fields(line);
    std::string field;
    std::getline(fields, field, ',');
    EXPECT_NEAR(std::stod(field), frame / 100.0, 5e-5);
    for (int v = 0; v < 15; ++v) {
      ASSERT_TRUE(std::getline(fields, field, ','));
      EXPECT_NEAR(std::stod(field), weights(frame, v), 5e-5);
    }
    EXPECT_FALSE(std::getline(fields, field, ','));
    ++frame;
  }
  EXPECT_EQ(frame, 60);
  EXPECT_THROW(FormatOculusCsv(motion, weights.leftCols(3)), std::invalid_argument);
}

/// Rhubarb's TSV grammar (README "Tab-separated values"): lines "S.CC<TAB>shape", shape one of
/// A–H, X; the first at 0.00; times increasing; a line only when the shape changes, except the
/// final line, which is the recording's end with X. Returns the cues as (start cs, shape).
std::vector<std::pair<int, char>> ParseRhubarbTsv(const std::string& text, int duration_cs) {
  static const std::regex kLine(R"(^(\d+)\.(\d\d)\t([A-HX])$)");
  std::vector<std::pair<int, char>> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::smatch m;
    if (!std::regex_match(line, m, kLine)) {
      ADD_FAILURE() << "not a Rhubarb TSV line: '" << line << "'";
      return {};
    }
    lines.emplace_back(std::stoi(m[1]) * 100 + std::stoi(m[2]), m[3].str()[0]);
  }
  EXPECT_TRUE(!text.empty() && text.back() == '\n');
  if (lines.empty()) {
    ADD_FAILURE() << "empty TSV";
    return {};
  }
  EXPECT_EQ(lines.front().first, 0);
  EXPECT_EQ(lines.back(), std::make_pair(duration_cs, 'X'));
  for (size_t i = 1; i + 1 < lines.size(); ++i) {
    EXPECT_GT(lines[i].first, lines[i - 1].first) << i;
    EXPECT_NE(lines[i].second, lines[i - 1].second) << i;
  }
  lines.pop_back();
  return lines;
}

TEST(VisemeTracks, RhubarbTsvParsesInRhubarbsFormatWithTheExpectedShapes) {
  const std::string tsv = FormatRhubarbTsv(Bot(), "en", 0.60);
  EXPECT_EQ(tsv, "0.00\tX\n0.10\tA\n0.18\tD\n0.40\tB\n0.48\tX\n0.60\tX\n");
  const auto cues = ParseRhubarbTsv(tsv, 60);
  EXPECT_EQ(cues.size(), 5u);
}

TEST(VisemeTracks, RhubarbJsonIsRhubarbsLayoutAndItsCuesTileTheDuration) {
  const std::string text = FormatRhubarbJson(Bot(), "en", "C:\\av\\bot.wav", 0.605);
  EXPECT_EQ(text,
            "{\n  \"metadata\": {\n    \"soundFile\": \"C:\\\\av\\\\bot.wav\",\n    \"duration\": 0.60\n  },\n"
            "  \"mouthCues\": [\n"
            "    { \"start\": 0.00, \"end\": 0.10, \"value\": \"X\" },\n"
            "    { \"start\": 0.10, \"end\": 0.18, \"value\": \"A\" },\n"
            "    { \"start\": 0.18, \"end\": 0.40, \"value\": \"D\" },\n"
            "    { \"start\": 0.40, \"end\": 0.48, \"value\": \"B\" },\n"
            "    { \"start\": 0.48, \"end\": 0.60, \"value\": \"X\" }\n  ]\n}\n");
  const nlohmann::json json = nlohmann::json::parse(text);
  EXPECT_EQ(json["metadata"]["soundFile"], "C:\\av\\bot.wav");
  const double duration = json["metadata"]["duration"];
  double at = 0;
  for (const auto& cue : json["mouthCues"]) {
    EXPECT_NEAR(cue["start"].get<double>(), at, 1e-9);
    EXPECT_GT(cue["end"].get<double>(), cue["start"].get<double>());
    at = cue["end"];
  }
  EXPECT_NEAR(at, duration, 1e-9);
}

TEST(VisemeTracks, RhubarbGivesShortCuesToANeighbourButKeepsClosures) {
  // "pau s aa m iy pau": s is 4 cs (given to aa, the longer neighbour), m 3 cs (a closure: kept).
  const std::vector<PhoneSegment> phones = {{"pau", 0, 0.10}, {"s", 0.10, 0.14}, {"aa", 0.14, 0.30},
                                            {"m", 0.30, 0.33}, {"iy", 0.33, 0.50}, {"pau", 0.50, 0.60}};
  const auto cues = RhubarbCues(phones, "en", 0.60);
  std::string shapes;
  for (const RhubarbCue& cue : cues) shapes += cue.shape;
  EXPECT_EQ(shapes, "XDABX");
  EXPECT_EQ(cues[1].start_cs, 10);
  EXPECT_EQ(cues[2].start_cs, 30);
  EXPECT_EQ(cues[2].end_cs, 33);
  ParseRhubarbTsv(FormatRhubarbTsv(phones, "en", 0.60), 60);
}

TEST(VisemeTracks, RhubarbAnEmptyAnimationIsOneClosedMouth) {
  EXPECT_EQ(FormatRhubarbTsv({}, "en", 0), "0.00\tX\n");
  const nlohmann::json json = nlohmann::json::parse(FormatRhubarbJson({}, "en", "a.wav", 0));
  ASSERT_EQ(json["mouthCues"].size(), 1u);
  EXPECT_EQ(json["mouthCues"][0]["value"], "X");
}

TEST(VisemeTracks, JapaneseUsesTheJapaneseTableAndResolvesTheGeminate) {
  // "kaQtaN" (かったん): the Q takes t's closure.
  const std::vector<PhoneSegment> phones = {{"pau", 0, 0.10}, {"k", 0.10, 0.17}, {"a", 0.17, 0.27},
                                            {"Q", 0.27, 0.45}, {"t", 0.45, 0.52}, {"a", 0.52, 0.62},
                                            {"N", 0.62, 0.80}, {"pau", 0.80, 0.90}};
  const nlohmann::json azure = nlohmann::json::parse(FormatAzureVisemes(phones, "ja"));
  std::vector<int> ids;
  for (const auto& event : azure) ids.push_back(event["visemeId"]);
  EXPECT_EQ(ids, (std::vector<int>{0, 20, 2, 19, 19, 2, 20, 0}));
  const std::string polly = FormatPollySpeechMarks(phones, {}, "ja");
  EXPECT_NE(polly.find("{\"time\":270,\"type\":\"viseme\",\"value\":\"t\"}"), std::string::npos) << polly;
  const FaceMotion motion = StillLips(phones, "ja", 0.90);
  const Eigen::MatrixXd weights = OculusVisemeWeights(motion);
  EXPECT_EQ(Dominant(weights, 36), Column("DD"));  // inside Q: t's closure
  EXPECT_EQ(Dominant(weights, 71), Column("kk"));  // N
  ParseRhubarbTsv(FormatRhubarbTsv(phones, "ja", 0.90), 90);
  EXPECT_NE(ErrorOf([&] { FormatAzureVisemes(phones, "en"); }).find("not a phone of the English"), std::string::npos);
}

TEST(VisemeTracks, AnUnknownPhoneIsRefusedByEveryFormat) {
  const std::vector<PhoneSegment> phones = {{"pau", 0, 0.1}, {"xx", 0.1, 0.2}};
  for (const std::string& error :
       {ErrorOf([&] { FormatAzureVisemes(phones, "en"); }), ErrorOf([&] { FormatPollySpeechMarks(phones, {}, "en"); }),
        ErrorOf([&] { FormatRhubarbTsv(phones, "en", 0.2); }),
        ErrorOf([&] { OculusVisemeWeights(StillLips(phones, "en", 0.2)); })})
    EXPECT_NE(error.find("phone 'xx'"), std::string::npos) << error;
}

TEST(VisemeTracks, TheBundleHoldsAllFiveFromTheMotion) {
  FaceMotion motion = StillLips(Bot(), "en", 0.60);
  motion.words = {{"bot", 0.10, 0.48}};
  const VisemeFiles files = FormatVisemeTracks(motion, "out.wav");
  EXPECT_EQ(files.oculus_csv, FormatOculusCsv(motion, OculusVisemeWeights(motion)));
  EXPECT_EQ(files.azure_json, FormatAzureVisemes(motion.phones, "en"));
  EXPECT_EQ(files.polly_jsonl, FormatPollySpeechMarks(motion.phones, motion.words, "en"));
  EXPECT_EQ(files.rhubarb_tsv, FormatRhubarbTsv(motion.phones, "en", 0.60));
  EXPECT_EQ(files.rhubarb_json, FormatRhubarbJson(motion.phones, "en", "out.wav", 0.60));
}

TEST(VisemeTracks, AFliteSentenceGivesWellFormedFilesOfEveryKind) {
  const frontend::Speech speech = frontend::SpeakWithFlite("The quick brown fox jumps over the lazy dog.");
  const double duration_s = speech.phones.back().end_s;
  FaceMotion motion = StillLips(speech.phones, "en", duration_s);
  motion.words = speech.words;
  const VisemeFiles files = FormatVisemeTracks(motion, "fox.wav");
  const auto cues = ParseRhubarbTsv(files.rhubarb_tsv, static_cast<int>(std::floor(motion.duration_s() * 100 + 1e-6)));
  EXPECT_GT(cues.size(), 15u);
  for (size_t i = 0; i + 1 < cues.size(); ++i) {
    if (cues[i].second != 'A') {
      EXPECT_GE(cues[i + 1].first - cues[i].first, 7) << i;
    }
  }
  EXPECT_EQ(nlohmann::json::parse(files.azure_json).size(), speech.phones.size());
  EXPECT_EQ(std::count(files.polly_jsonl.begin(), files.polly_jsonl.end(), '\n'),
            static_cast<long>(speech.phones.size() + speech.words.size()));
  EXPECT_EQ(std::count(files.oculus_csv.begin(), files.oculus_csv.end(), '\n'), motion.frames() + 1);
}

}  // namespace
}  // namespace viaface::synth
