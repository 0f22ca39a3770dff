#include "viaface/frontend/viseme_tables.h"

#include <cctype>
#include <map>

#include "viaface/base/error.h"

namespace viaface::frontend {
namespace {

// OVRLipSync viseme indices.
enum Oculus { sil, PP, FF, TH, DD, kk, CH, SS, nn, RR, aa, E, I, O, U };

struct Row {
  const char* phone;
  int oculus;
  int azure;
  const char* polly;
  const char* rhubarb;         // allowed shapes, preferred first
  const char* rhubarb_second;  // diphthong's second part ("" if none)
};

// English: flite's cmu_us_slt phones (39 ARPAbet phones, "ax", "pau").
//  Oculus: Meta's "Viseme Reference" (OVRLipSync docs) lists example phonemes per viseme: PP p b m;
//    FF f v; TH th; DD t d; kk k g; CH tS dZ S; SS s z; nn n l; RR r; aa A:; E e; I ih; O oh;
//    U ou. The rest by articulation (this project's choice): open vowels ae ah ay aw → aa (ay, aw
//    start open); mid vowels eh ey ax → E; er → RR (r-coloured); iy y → I; ao ow oy → O;
//    uh uw w → U; zh → CH; dh → TH; ng → kk (velar); hh → kk (following Polly's h → k).
//  Azure: Microsoft SAPI SPVISEMES / Azure Speech "map phonemes to visemes" (IDs 0–21), every
//    ARPAbet phone listed there (hh = "h").
//  Polly: AWS Polly developer guide, "Phoneme/Viseme table, English (US)" (ph-table-english-us,
//    viseme.md), IPA rows read as ARPAbet: ax ə → @; ae æ, ay aɪ, aw aʊ, aa ɑ → a; ey eɪ → e;
//    er ɝ, eh ɛ, ah ʌ → E; iy i, ih ɪ, y j → i; ow oʊ → o; ao ɔ, oy ɔɪ → O; uw u, uh ʊ, w → u.
//    l: the awsdocs/amazon-polly-developer-guide table (archived 2023) says t; the current
//    docs.aws.amazon.com page says l, a value outside the other documented visemes — we keep t.
//  Rhubarb: the shape sets of Rhubarb's animation/animationRules.cpp (getShapeSets); the
//    duration-dependent ones (ah ay aw er l) are in RhubarbShapes below.
constexpr Row kEnglish[] = {
    {"pau", sil, 0, "sil", "X", ""},
    {"aa", aa, 2, "a", "D", ""},     {"ae", aa, 1, "a", "C", ""},     {"ah", aa, 1, "E", "C", ""},
    {"ao", O, 3, "O", "E", ""},      {"aw", aa, 9, "a", "C", "E"},    {"ax", E, 1, "@", "BC", ""},
    {"ay", aa, 11, "a", "C", "B"},   {"eh", E, 4, "E", "C", ""},      {"er", RR, 5, "E", "E", ""},
    {"ey", E, 4, "e", "C", "B"},     {"ih", I, 6, "i", "B", ""},      {"iy", I, 6, "i", "B", ""},
    {"ow", O, 8, "o", "E", "F"},     {"oy", O, 10, "O", "E", "B"},    {"uh", U, 4, "u", "F", ""},
    {"uw", U, 7, "u", "F", ""},
    {"b", PP, 21, "p", "A", ""},     {"ch", CH, 16, "S", "BF", ""},   {"d", DD, 19, "t", "BF", ""},
    {"dh", TH, 17, "T", "BF", ""},   {"f", FF, 18, "f", "G", ""},     {"g", kk, 20, "k", "BCEFH", ""},
    {"hh", kk, 12, "k", "ABCDEFGHX", ""}, {"jh", CH, 16, "S", "BF", ""}, {"k", kk, 20, "k", "BCEFH", ""},
    {"l", nn, 14, "t", "BEFH", ""},  {"m", PP, 21, "p", "A", ""},     {"n", nn, 19, "t", "BCFH", ""},
    {"ng", kk, 20, "k", "BCEF", ""}, {"p", PP, 21, "p", "A", ""},     {"r", RR, 13, "r", "BEF", ""},
    {"s", SS, 15, "s", "BF", ""},    {"sh", CH, 16, "S", "BF", ""},   {"t", DD, 19, "t", "BF", ""},
    {"th", TH, 17, "T", "BF", ""},   {"v", FF, 18, "f", "G", ""},     {"w", U, 7, "u", "F", ""},
    {"y", I, 6, "i", "BCF", ""},     {"z", SS, 15, "s", "BF", ""},    {"zh", CH, 16, "S", "BF", ""},
};

// Japanese: the front end's phonemes, each given the row of the English phone articulated like
// it (this project's mapping; no vendor publishes one for these phonemes):
//   a a: [a] open → as aa; i i: → as iy; u u: [ɯ] close back, lips compressed (no table has a
//   compressed-lip class) → as uw; e e: [e̞] → as ey/eh (Polly e, the close-mid front viseme);
//   o o: → as ow without its glide; k g ky gy → k; s z → s; t d → t; n ny → n; h hy → hh;
//   b p m by py my → b p m; y → y; r ry, the alveolar flap [ɾ] → as d (Polly's own es-US table
//   gives ɾ → t); w [ɰ] → w; f [ɸ] → f (lips narrowed, as the codex classes it); sh ch j → sh ch jh;
//   ts → s (the sibilant release shows; Polly's Cantonese table gives tsʰ → s); N, the moraic
//   nasal, → ng (dorsal, as the codex classes it); Q alone → k (see ResolveGeminates).
constexpr Row kJapanese[] = {
    {"pau", sil, 0, "sil", "X", ""},
    {"a", aa, 2, "a", "D", ""},   {"a:", aa, 2, "a", "D", ""},  {"i", I, 6, "i", "B", ""},
    {"i:", I, 6, "i", "B", ""},   {"u", U, 7, "u", "F", ""},    {"u:", U, 7, "u", "F", ""},
    {"e", E, 4, "e", "C", ""},    {"e:", E, 4, "e", "C", ""},   {"o", O, 8, "o", "E", ""},
    {"o:", O, 8, "o", "E", ""},
    {"k", kk, 20, "k", "BCEFH", ""}, {"g", kk, 20, "k", "BCEFH", ""}, {"ky", kk, 20, "k", "BCEFH", ""},
    {"gy", kk, 20, "k", "BCEFH", ""}, {"s", SS, 15, "s", "BF", ""},    {"z", SS, 15, "s", "BF", ""},
    {"t", DD, 19, "t", "BF", ""},    {"d", DD, 19, "t", "BF", ""},    {"n", nn, 19, "t", "BCFH", ""},
    {"ny", nn, 19, "t", "BCFH", ""}, {"h", kk, 12, "k", "ABCDEFGHX", ""}, {"hy", kk, 12, "k", "ABCDEFGHX", ""},
    {"b", PP, 21, "p", "A", ""},     {"p", PP, 21, "p", "A", ""},     {"m", PP, 21, "p", "A", ""},
    {"by", PP, 21, "p", "A", ""},    {"py", PP, 21, "p", "A", ""},    {"my", PP, 21, "p", "A", ""},
    {"y", I, 6, "i", "BCF", ""},     {"r", DD, 19, "t", "BF", ""},    {"ry", DD, 19, "t", "BF", ""},
    {"w", U, 7, "u", "F", ""},       {"f", FF, 18, "f", "G", ""},     {"sh", CH, 16, "S", "BF", ""},
    {"ch", CH, 16, "S", "BF", ""},   {"j", CH, 16, "S", "BF", ""},    {"ts", SS, 15, "s", "BF", ""},
    {"N", kk, 20, "k", "BCEF", ""},  {"Q", kk, 20, "k", "BCEFH", ""},
};

bool IsJapanese(std::string_view language) { return language == "ja"; }

template <size_t N>
std::map<std::string, const Row*, std::less<>> Index(const Row (&rows)[N]) {
  std::map<std::string, const Row*, std::less<>> index;
  for (const Row& row : rows) index.emplace(row.phone, &row);
  return index;
}

const Row& Lookup(std::string_view phone, std::string_view language, std::string_view table) {
  static const auto english = Index(kEnglish);
  static const auto japanese = Index(kJapanese);
  const auto& index = IsJapanese(language) ? japanese : english;
  const std::string key = NormaliseVisemePhone(phone, language);
  const auto it = index.find(key);
  if (it == index.end())
    throw InputError("viseme table " + std::string(table), "phone '" + std::string(phone) + "'",
                     std::string("not a phone of the ") + (IsJapanese(language) ? "Japanese" : "English") +
                         " front end");
  return *it->second;
}

bool IsPause(std::string_view phone) { return NormaliseVisemePhone(phone, "") == "pau"; }

}  // namespace

const std::array<std::string_view, kOculusVisemeCount>& OculusVisemeNames() {
  static const std::array<std::string_view, kOculusVisemeCount> names = {
      "sil", "PP", "FF", "TH", "DD", "kk", "CH", "SS", "nn", "RR", "aa", "E", "I", "O", "U"};
  return names;
}

std::string NormaliseVisemePhone(std::string_view phone, std::string_view language) {
  if (IsJapanese(language) && (phone == "N" || phone == "Q")) return std::string(phone);
  std::string out;
  for (char c : phone)
    if (!std::isdigit(static_cast<unsigned char>(c))) out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (out == "sil" || out == "sp" || out == "h#") return "pau";
  return out;
}

int OculusViseme(std::string_view phone, std::string_view language) {
  return Lookup(phone, language, "oculus").oculus;
}

int AzureVisemeId(std::string_view phone, std::string_view language) {
  return Lookup(phone, language, "azure").azure;
}

std::string_view PollyViseme(std::string_view phone, std::string_view language) {
  return Lookup(phone, language, "polly").polly;
}

RhubarbRule RhubarbShapes(std::string_view phone, std::string_view language, double duration_s) {
  const Row& row = Lookup(phone, language, "rhubarb");
  if (!IsJapanese(language)) {
    // Rhubarb's length-dependent rules (animationRules.cpp), thresholds in centiseconds there.
    const std::string key = NormaliseVisemePhone(phone, language);
    if (key == "ah") return {duration_s < 0.20 ? "C" : "D", ""};
    if (key == "ay") return {duration_s < 0.20 ? "C" : "D", "B"};
    if (key == "aw") return {duration_s < 0.30 ? "C" : "D", "E"};
    if (key == "er") return {duration_s < 0.07 ? "BC" : "E", ""};  // short er: like the schwa
    if (key == "l") return {duration_s < 0.20 ? "BEFH" : "H", ""};
  }
  return {row.rhubarb, row.rhubarb_second};
}

std::vector<PhoneSegment> ResolveGeminates(std::vector<PhoneSegment> phones, std::string_view language) {
  if (!IsJapanese(language)) return phones;
  for (size_t i = 0; i < phones.size(); ++i) {
    if (phones[i].phone != "Q") continue;
    size_t next = i + 1;
    while (next < phones.size() && phones[next].phone == "Q") ++next;
    if (next < phones.size() && !IsPause(phones[next].phone)) {
      phones[i].phone = phones[next].phone;
    } else if (i > 0) {
      phones[i].phone = phones[i - 1].phone;  // already resolved if it was a Q itself
    } else {
      phones[i].phone = "pau";
    }
  }
  return phones;
}

}  // namespace viaface::frontend
