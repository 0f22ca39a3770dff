// The mapping from a front end's phones onto a codex's phone set (synth/phone_mapping.h).
#include "viaface/synth/phone_mapping.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "error_of.h"
#include "test_assets.h"
#include "viaface/base/error.h"
#include "viaface/codex/codex.h"
#include "viaface/frontend/language.h"
#include "viaface/frontend/spoken_chunk.h"

namespace viaface::synth {
namespace {

std::string Joined(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "" : " ") + s;
  return out;
}

/// A codex of the given phones: one utterance through them, one channel, a via point per phone.
codex::Codex TinyCodex(const std::vector<std::string>& phones, const std::string& language = "en") {
  codex::CodexContents contents;
  contents.phones = phones;
  contents.channels.basis = codex::ChannelBasis::kMarkers;
  contents.channels.channel_names = {"LIP_UPPER.y"};
  contents.provenance.language = language;
  codex::CodexUtterance u;
  u.id = "u1";
  const int n = static_cast<int>(phones.size());
  u.via.positions.resize(n + 1, 1);
  for (int i = 0; i < n; ++i) {
    u.phones.push_back({i, 0.1 * i, 0.1 * (i + 1)});
    u.via.times.push_back(0.1 * i);
    u.via.positions(i, 0) = i % 2;
  }
  u.via.times.push_back(0.1 * n);
  u.via.positions(n, 0) = 0;
  contents.utterances.push_back(u);
  return codex::Codex::FromContents(std::move(contents), "tiny.codex");
}

std::vector<std::string> Without(std::vector<std::string> phones, const std::set<std::string>& drop) {
  phones.erase(std::remove_if(phones.begin(), phones.end(), [&](const std::string& p) { return drop.count(p) > 0; }),
               phones.end());
  return phones;
}

std::string WriteFile(const std::filesystem::path& dir, const std::string& name, const std::string& text) {
  const std::filesystem::path path = dir / name;
  std::ofstream(path) << text;
  return path.string();
}

TEST(PhoneMapping, IsTheIdentityWhenTheCodexHasEveryPhone) {
  const std::vector<std::string> inventory = frontend::FrontEndPhoneInventory(frontend::Language::kEnglish);
  const PhoneMapping mapping = CheckPhoneMapping(TinyCodex(inventory), "tiny.codex", frontend::Language::kEnglish);
  ASSERT_EQ(mapping.map.size(), inventory.size());
  for (const std::string& p : inventory) EXPECT_EQ(mapping.Map(p), p);
  EXPECT_TRUE(mapping.fallbacks.empty());
  EXPECT_THROW(mapping.Map("xx"), InputError);
}

TEST(PhoneMapping, NamesAreMatchedAfterNormalisation) {
  // A codex with stressed vowels, upper-case names and "SIL" for the pause (as imported labels
  // may be) still matches; its "N" is the Japanese moraic nasal (NormalisePhoneName keeps it),
  // so the English "n" is not matched to it.
  std::vector<std::string> names;
  for (const std::string& p : frontend::FrontEndPhoneInventory(frontend::Language::kEnglish)) {
    std::string name = p;
    for (char& c : name) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    if (p == "pau") name = "SIL";
    if (std::string("aeiou").find(p[0]) != std::string::npos) name += "1";
    names.push_back(name);
  }
  const PhoneMapping mapping = CheckPhoneMapping(TinyCodex(names), "tiny.codex", frontend::Language::kEnglish);
  EXPECT_EQ(mapping.Map("zh"), "ZH");
  EXPECT_EQ(mapping.Map("aa"), "AA1");
  EXPECT_EQ(mapping.Map("pau"), "SIL");
  EXPECT_EQ(mapping.Map("n"), "D");  // alveolar; "N" is dorsal
  EXPECT_EQ(Joined(mapping.fallbacks), "n → D (same viseme class 'alveolar')");
}

TEST(PhoneMapping, MissingPhonesFallBackWithinTheirVisemeClassByPreference) {
  const std::vector<std::string> inventory = frontend::FrontEndPhoneInventory(frontend::Language::kEnglish);
  const PhoneMapping mapping =
      CheckPhoneMapping(TinyCodex(Without(inventory, {"zh", "oy", "th"})), "tiny.codex", frontend::Language::kEnglish);
  EXPECT_EQ(mapping.Map("zh"), "sh");
  EXPECT_EQ(mapping.Map("oy"), "ow");
  EXPECT_EQ(mapping.Map("th"), "dh");
  EXPECT_EQ(mapping.Map("p"), "p");
  EXPECT_EQ(Joined(mapping.fallbacks),
            "oy → ow (same viseme class 'round-vowel') th → dh (same viseme class 'dental') "
            "zh → sh (same viseme class 'postalveolar')");
  // Without the preferred stand-ins: the first of the class alphabetically.
  const PhoneMapping second = CheckPhoneMapping(TinyCodex(Without(inventory, {"zh", "sh", "jh"})), "tiny.codex",
                                                frontend::Language::kEnglish);
  EXPECT_EQ(second.Map("zh"), "ch");
  EXPECT_EQ(second.Map("sh"), "ch");
}

TEST(PhoneMapping, APhoneWithNoStandInIsAnErrorNamingTheCodexAndThePhone) {
  const std::vector<std::string> inventory = frontend::FrontEndPhoneInventory(frontend::Language::kEnglish);
  const InputError error = testing::ThrownError([&] {
    CheckPhoneMapping(TinyCodex(Without(inventory, {"th", "dh"})), "tiny.codex", frontend::Language::kEnglish);
  });
  EXPECT_EQ(error.file(), "tiny.codex");
  EXPECT_EQ(error.place(), "phone 'dh'");
  EXPECT_NE(error.cause().find("dental"), std::string::npos) << error.what();
  // A Japanese codex cannot express English at all (th, dh have no Japanese counterpart).
  const auto japanese = frontend::FrontEndPhoneInventory(frontend::Language::kJapanese);
  const InputError cross =
      testing::ThrownError([&] { CheckPhoneMapping(TinyCodex(japanese, "ja"), "ja.codex", frontend::Language::kEnglish); });
  EXPECT_EQ(cross.file(), "ja.codex");
  EXPECT_EQ(cross.place().substr(0, 7), "phone '");
}

TEST(PhoneMapping, JapaneseMoraicNNeverBecomesTheConsonantN) {
  const std::vector<std::string> inventory = frontend::FrontEndPhoneInventory(frontend::Language::kJapanese);
  const PhoneMapping mapping =
      CheckPhoneMapping(TinyCodex(Without(inventory, {"N", "a:", "ny"}), "ja"), "ja.codex", frontend::Language::kJapanese);
  EXPECT_EQ(mapping.Map("N"), "g");   // dorsal: ng (absent), then g
  EXPECT_EQ(mapping.Map("a:"), "a");
  EXPECT_EQ(mapping.Map("ny"), "y");  // dorsal: N (absent), then y
  EXPECT_EQ(mapping.Map("n"), "n");
  EXPECT_EQ(mapping.Map("r"), "r");
}

TEST(PhoneMapping, AMappingFileOverridesAndIsChecked) {
  const auto dir = testing::ScratchDir("phone-mapping");
  const std::vector<std::string> inventory = frontend::FrontEndPhoneInventory(frontend::Language::kEnglish);
  const codex::Codex codex = TinyCodex(Without(inventory, {"zh"}));
  const PhoneMapping mapping = CheckPhoneMapping(codex, "tiny.codex", frontend::Language::kEnglish,
                                                 WriteFile(dir, "good.json", R"({"zh": "jh", "ax": "ah"})"));
  EXPECT_EQ(mapping.Map("zh"), "jh");
  EXPECT_EQ(mapping.Map("ax"), "ah");
  EXPECT_TRUE(mapping.fallbacks.empty());

  const std::string lacks = WriteFile(dir, "lacks.json", R"({"zh": "xx"})");
  const InputError missing = testing::ThrownError([&] { CheckPhoneMapping(codex, "tiny.codex", frontend::Language::kEnglish, lacks); });
  EXPECT_EQ(missing.file(), lacks);
  EXPECT_EQ(missing.place(), "key 'zh'");
  EXPECT_NE(missing.cause().find("tiny.codex lacks"), std::string::npos) << missing.what();

  const std::string unknown = WriteFile(dir, "unknown.json", R"({"qq": "aa"})");
  EXPECT_EQ(testing::ThrownError([&] { CheckPhoneMapping(codex, "c", frontend::Language::kEnglish, unknown); }).place(), "key 'qq'");
  const std::string number = WriteFile(dir, "number.json", R"({"zh": 3})");
  EXPECT_EQ(testing::ThrownError([&] { CheckPhoneMapping(codex, "c", frontend::Language::kEnglish, number); }).place(), "key 'zh'");
  const std::string array = WriteFile(dir, "array.json", R"(["zh", "sh"])");
  EXPECT_NE(testing::ThrownError([&] { CheckPhoneMapping(codex, "c", frontend::Language::kEnglish, array); }).cause().find("JSON object"),
            std::string::npos);
  const std::string broken = WriteFile(dir, "broken.json", "{\"zh\": ");
  EXPECT_EQ(testing::ThrownError([&] { CheckPhoneMapping(codex, "c", frontend::Language::kEnglish, broken); }).place(), "line 1, column 8");
  EXPECT_EQ(testing::ThrownError([&] { CheckPhoneMapping(codex, "c", frontend::Language::kEnglish, (dir / "none.json").string()); }).file(),
            (dir / "none.json").string());
  std::filesystem::remove_all(dir);
}

// flite's excitation noise comes from rand(): the same text gives the same samples however much
// else was spoken before it in the process (say speaks chunks on a second thread, in turn).
}  // namespace
}  // namespace viaface::synth
