// Viseme classes of the phones of both front ends (phone_classes.h): a fixed table, looked up by
// the exact name first (the Japanese "N" and "Q" are case-significant), then lower-cased without
// ARPAbet stress digits.
#include "viaface/codex/phone_classes.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <utility>

namespace viaface::codex {

namespace {

struct PhoneClass {
  std::string_view phone, viseme;
};

// Grouped by what the lips and jaw do (phone_classes.h lists the same table). The Japanese
// moraic nasal N and geminate Q take the articulation of the next consonant; on the lips they
// look like a held dorsal closure, so they go with the dorsals.
constexpr std::array kClasses = std::to_array<PhoneClass>({
    {"pau", "silence"},         {"sil", "silence"},       {"sp", "silence"},       {"h#", "silence"},
    {"#", "silence"},
    {"p", "bilabial"},          {"b", "bilabial"},        {"m", "bilabial"},       {"py", "bilabial"},
    {"by", "bilabial"},         {"my", "bilabial"},
    {"f", "labiodental"},       {"v", "labiodental"},     {"\xC9\xB8", "labiodental"},  // ɸ
    {"th", "dental"},           {"dh", "dental"},
    {"t", "alveolar"},          {"d", "alveolar"},        {"n", "alveolar"},       {"s", "alveolar"},
    {"z", "alveolar"},          {"l", "alveolar"},        {"ts", "alveolar"},
    {"sh", "postalveolar"},     {"zh", "postalveolar"},   {"ch", "postalveolar"},  {"jh", "postalveolar"},
    {"j", "postalveolar"},
    {"w", "rounded"},           {"r", "rounded"},         {"er", "rounded"},
    {"k", "dorsal"},            {"g", "dorsal"},          {"ng", "dorsal"},        {"y", "dorsal"},
    {"hh", "dorsal"},           {"h", "dorsal"},          {"ky", "dorsal"},        {"gy", "dorsal"},
    {"hy", "dorsal"},           {"ny", "dorsal"},         {"ry", "dorsal"},        {"N", "dorsal"},
    {"Q", "dorsal"},
    {"aa", "open"},             {"ae", "open"},           {"ah", "open"},          {"ay", "open"},
    {"aw", "open"},             {"a", "open"},            {"a:", "open"},
    {"eh", "mid"},              {"ey", "mid"},            {"e", "mid"},            {"e:", "mid"},
    // Schwa (ARPAbet "ax"): a mid central vowel, the jaw half open and the lips neutral, so it
    // looks like eh rather than the wide-open ah.
    {"ax", "mid"},
    {"iy", "close"},            {"ih", "close"},          {"i", "close"},          {"i:", "close"},
    {"uw", "round-vowel"},      {"uh", "round-vowel"},    {"ow", "round-vowel"},   {"oy", "round-vowel"},
    {"ao", "round-vowel"},      {"o", "round-vowel"},     {"o:", "round-vowel"},   {"u", "round-vowel"},
    {"u:", "round-vowel"},
});

const PhoneClass* Find(std::string_view phone) {
  const auto* it =
      std::find_if(kClasses.begin(), kClasses.end(), [&](const PhoneClass& c) { return c.phone == phone; });
  return it == kClasses.end() ? nullptr : it;
}

/// Without trailing ARPAbet stress digits ("AA1" → "AA"); a name of digits alone is kept.
std::string_view WithoutStress(std::string_view phone) {
  std::size_t end = phone.size();
  while (end > 1 && std::isdigit(static_cast<unsigned char>(phone[end - 1]))) --end;
  return phone.substr(0, end);
}

std::string Lower(std::string_view text) {
  std::string out(text);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

}  // namespace

std::string VisemeClass(std::string_view phone, std::string_view language) {
  const std::string_view bare = WithoutStress(phone);
  // The Japanese r is an alveolar flap with the lips at rest, unlike the rounded English r.
  if (language == "ja" && (bare == "r" || bare == "R")) return "alveolar";
  if (const PhoneClass* exact = Find(bare)) return std::string(exact->viseme);
  const std::string lower = Lower(bare);
  if (const PhoneClass* folded = Find(lower)) return std::string(folded->viseme);
  return lower;
}

bool IsSilencePhone(std::string_view phone) { return VisemeClass(phone) == "silence"; }

}  // namespace viaface::codex
