// Phone → viseme tables of four lip-sync vocabularies (Oculus/Meta OVRLipSync, Azure/SAPI viseme
// IDs, Amazon Polly visemes, Rhubarb Lip Sync mouth shapes) for both front ends' phones.
// Sources and every row: docs/visemes.md and viseme_tables.cpp.
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "viaface/frontend/speech.h"

namespace viaface::frontend {

inline constexpr int kOculusVisemeCount = 15;

/// The 15 OVRLipSync visemes in the SDK's order (index = OVRLipSync viseme index and the value
/// of XrFaceTrackingVisemeMETA): sil PP FF TH DD kk CH SS nn RR aa E I O U (the SDK's enum
/// spells the last three ih oh ou; Ready Player Me's morph targets viseme_I, viseme_O, viseme_U).
const std::array<std::string_view, kOculusVisemeCount>& OculusVisemeNames();

/// The canonical spelling of a phone for the tables: lower case, ARPAbet stress digits dropped
/// ("AA1" → "aa"), except that for language "ja" the moraic nasal "N" and geminate "Q" are kept
/// as written (they are not "n" and "q"). Pauses: "pau", "sil", "sp" and "h#" all become "pau".
std::string NormaliseVisemePhone(std::string_view phone, std::string_view language);

/// The viseme of a phone (after NormaliseVisemePhone) in each table; language "ja" uses the
/// Japanese table, anything else the English (flite ARPAbet) one. A phone the table lacks throws
/// InputError("viseme table <name>", "phone '<phone>'", …): no silent default.
/// A bare Japanese "Q" maps like k (the codex's "dorsal" class); the formatters first give it its
/// following consonant's articulation (ResolveGeminates).
int OculusViseme(std::string_view phone, std::string_view language);       // 0..14, OculusVisemeNames()
int AzureVisemeId(std::string_view phone, std::string_view language);      // 0..21 (SAPI SPVISEMES)
std::string_view PollyViseme(std::string_view phone, std::string_view language);  // "p", "@", "sil", …

/// Rhubarb's rule for a phone: the mouth shapes it allows, in order of preference (Rhubarb's own
/// shape sets, animation/animationRules.cpp), and for a diphthong the shapes of its second part,
/// which starts at 60 % of the phone. Some English rules depend on the phone's length (AH, AY,
/// AW, ER, L), as in Rhubarb. shapes "ABCDEFGHX" (any shape) means the mouth anticipates the
/// next phone (HH, as in Rhubarb's own 'Hi' example).
struct RhubarbRule {
  std::string_view shapes;         // e.g. "BF", "A", "D"
  std::string_view second_shapes;  // "" unless a diphthong
};
RhubarbRule RhubarbShapes(std::string_view phone, std::string_view language, double duration_s);

/// For language "ja": each geminate "Q" (っ, the held closure before a doubled consonant) takes the
/// phone whose closure it holds, the next phone (before a pause or at the end: the previous
/// phone; alone: "pau"), keeping its own timing. Other languages: unchanged.
std::vector<PhoneSegment> ResolveGeminates(std::vector<PhoneSegment> phones, std::string_view language);

}  // namespace viaface::frontend
