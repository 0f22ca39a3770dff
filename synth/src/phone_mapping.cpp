#include "viaface/synth/phone_mapping.h"

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "viaface/base/error.h"
#include "viaface/base/json_reading.h"
#include "viaface/codex/codex_building.h"
#include "viaface/codex/phone_classes.h"
#include "viaface/frontend/spoken_chunk.h"

namespace viaface::synth {

using frontend::Language;

namespace {

// ---------------------------------------------------------------------------------------------
// Phone mapping

/// Preferred stand-ins for a phone the codex lacks, most similar first (only those of the
/// phone's own viseme class are ever used; after them, the class's other phones alphabetically).
const std::map<std::string, std::vector<std::string>>& Preferences() {
  static const std::map<std::string, std::vector<std::string>> table = {
      // English (flite's ARPAbet)
      {"p", {"b", "m", "py"}},   {"b", {"p", "m", "by"}},  {"m", {"b", "p", "my"}},
      {"f", {"v"}},              {"v", {"f"}},             {"th", {"dh"}},            {"dh", {"th"}},
      {"t", {"d", "s", "n"}},    {"d", {"t", "z", "n"}},   {"n", {"d", "t", "l"}},    {"s", {"z", "t", "ts"}},
      {"z", {"s", "d"}},         {"l", {"d", "n", "r"}},
      {"sh", {"zh", "ch", "jh", "j"}}, {"zh", {"sh", "jh", "j", "ch"}}, {"ch", {"jh", "sh", "j"}},
      {"jh", {"ch", "zh", "j", "sh"}},
      {"w", {"r", "er"}},        {"r", {"er", "w"}},       {"er", {"r", "w"}},
      {"k", {"g", "ng", "ky"}},  {"g", {"k", "ng", "gy"}}, {"ng", {"g", "k", "N"}},   {"hh", {"h", "k", "y"}},
      {"y", {"hh", "iy"}},
      {"aa", {"ah", "a", "ae", "ay", "aw"}}, {"ae", {"aa", "ah", "a", "eh"}}, {"ah", {"aa", "ax", "a", "ae"}},
      {"ay", {"aa", "ae", "a"}}, {"aw", {"aa", "ah", "a"}}, {"ax", {"ah", "eh", "a"}},
      {"eh", {"ey", "e", "ae"}}, {"ey", {"eh", "e"}},      {"iy", {"ih", "i"}},       {"ih", {"iy", "i"}},
      {"uw", {"uh", "u", "ow"}}, {"uh", {"uw", "u", "ow"}}, {"ow", {"ao", "o", "uw"}}, {"oy", {"ow", "ao", "o"}},
      {"ao", {"ow", "o", "aa"}},
      // Japanese (the mora front end)
      {"a", {"a:", "aa", "ah"}}, {"i", {"i:", "iy", "ih"}}, {"u", {"u:", "uw", "uh"}}, {"e", {"e:", "eh", "ey"}},
      {"o", {"o:", "ow", "ao"}}, {"a:", {"a", "aa"}},       {"i:", {"i", "iy"}},       {"u:", {"u", "uw"}},
      {"e:", {"e", "ey"}},       {"o:", {"o", "ow"}},
      {"ky", {"k", "gy", "g"}},  {"gy", {"g", "ky", "k"}}, {"ny", {"N", "y", "ng"}},  {"hy", {"h", "hh", "y"}},
      {"ry", {"y", "r"}},        {"by", {"b", "p", "m"}},   {"py", {"p", "b", "m"}},   {"my", {"m", "b", "p"}},
      {"h", {"hh", "k"}},        {"ts", {"t", "s", "z"}},   {"j", {"jh", "ch", "zh", "sh"}},
      {"N", {"ng", "g", "k"}},   {"Q", {"k", "g"}},
      {"pau", {"sil", "sp", "h#"}},
  };
  return table;
}

/// The codex's own name for `phone`: exactly, else the first codex phone with the same name
/// after codex::NormalisePhoneName on both sides ("ZH" for "zh", "AA1" for "aa") when the two are
/// of one viseme class (so the Japanese moraic "N" never becomes the consonant "n"); nullptr
/// when the codex has neither.
const std::string* CodexPhoneNamed(const codex::Codex& codex, const std::string& phone, const std::string& language) {
  if (const int index = codex.PhoneIndex(phone); index >= 0) return &codex.phones()[index];
  const std::string normalised = codex::NormalisePhoneName(phone);
  const std::string viseme = codex::VisemeClass(phone, language);
  const std::string& codex_language = codex.contents().provenance.language;
  for (const std::string& candidate : codex.phones())
    if (codex::NormalisePhoneName(candidate) == normalised && codex::VisemeClass(candidate, codex_language) == viseme)
      return &candidate;
  return nullptr;
}

/// Whether a codex phone is `preferred` (a normalised name from Preferences()).
bool IsNamed(const std::string& codex_phone, const std::string& preferred) {
  return codex_phone == preferred || codex::NormalisePhoneName(codex_phone) == preferred;
}

std::string Joined(const std::vector<std::string>& names, size_t limit = 60) {
  std::string out;
  for (size_t i = 0; i < names.size() && i < limit; ++i) out += (i > 0 ? " " : "") + names[i];
  if (names.size() > limit) out += " …";
  return out;
}

std::string LanguageName(frontend::Language language) { return language == frontend::Language::kEnglish ? "English" : "Japanese"; }

std::map<std::string, std::string> ReadMappingFile(const std::string& path, const std::vector<std::string>& inventory,
                                                   frontend::Language language) {
  std::map<std::string, std::string> entries;
  if (path.empty()) return entries;
  if (!std::filesystem::is_regular_file(path)) throw InputError(path, "", "cannot open the phone-mapping file");
  const nlohmann::json root = base::ReadJsonFile(path);
  if (!root.is_object())
    throw InputError(path, "", "a phone mapping is a JSON object {\"front-end phone\": \"codex phone\", …}");
  const std::set<std::string> known(inventory.begin(), inventory.end());
  for (const auto& [key, value] : root.items()) {
    if (!value.is_string()) throw InputError(path, "key '" + key + "'", "the codex phone must be a string");
    if (!known.count(key))
      throw InputError(path, "key '" + key + "'",
                       "not a phone of the " + LanguageName(language) + " front end (its phones: " + Joined(inventory) + ")");
    entries[key] = value.get<std::string>();
  }
  return entries;
}

}  // namespace

const std::string& PhoneMapping::Map(const std::string& front_end_phone) const {
  const auto it = map.find(front_end_phone);
  if (it == map.end())
    throw InputError("phone mapping", "phone '" + front_end_phone + "'", "not a phone of the front end's inventory");
  return it->second;
}

PhoneMapping CheckPhoneMapping(const codex::Codex& codex, const std::string& codex_name, frontend::Language language,
                               const std::string& mapping_file) {
  const std::vector<std::string> inventory = frontend::FrontEndPhoneInventory(language);
  const std::map<std::string, std::string> entries = ReadMappingFile(mapping_file, inventory, language);
  const std::string front_language(ToString(language));
  const std::string& codex_language = codex.contents().provenance.language;
  PhoneMapping mapping;
  for (const std::string& phone : inventory) {
    if (const auto entry = entries.find(phone); entry != entries.end()) {
      const std::string* target = CodexPhoneNamed(codex, entry->second, codex_language);
      if (target == nullptr)
        throw InputError(mapping_file, "key '" + phone + "'",
                         "maps to '" + entry->second + "', which " + codex_name + " lacks (its phones: " +
                             Joined(codex.phones()) + ")");
      mapping.map[phone] = *target;
      continue;
    }
    if (const std::string* same = CodexPhoneNamed(codex, phone, front_language)) {
      mapping.map[phone] = *same;
      continue;
    }
    const std::string viseme = codex::VisemeClass(phone, front_language);
    std::vector<std::string> candidates;
    for (const std::string& c : codex.phones())
      if (codex::VisemeClass(c, codex_language) == viseme) candidates.push_back(c);
    if (candidates.empty())
      throw InputError(codex_name, "phone '" + phone + "'",
                       "the " + LanguageName(language) + " front end says '" + phone + "' (viseme class '" + viseme +
                           "'), and the codex has neither it nor another phone of that class (its phones: " +
                           Joined(codex.phones()) + "); map it in a phone-mapping file, e.g. {\"" + phone +
                           "\": \"…\"}");
    std::sort(candidates.begin(), candidates.end());
    std::string choice = candidates.front();
    if (const auto preferred = Preferences().find(phone); preferred != Preferences().end()) {
      for (const std::string& p : preferred->second) {
        const auto named = std::find_if(candidates.begin(), candidates.end(), [&](const std::string& c) { return IsNamed(c, p); });
        if (named != candidates.end()) {
          choice = *named;
          break;
        }
      }
    }
    mapping.map[phone] = choice;
    mapping.fallbacks.push_back(phone + " → " + choice + " (same viseme class '" + viseme + "')");
  }
  return mapping;
}

}  // namespace viaface::synth
