// The mapping from a front end's phones onto a codex's phone set, checked when the codex is
// loaded: identity where the codex has the phone, a mapping file's entries, else a same-viseme
// fallback that is reported.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "viaface/codex/codex.h"
#include "viaface/frontend/language.h"

namespace viaface::synth {

/// Front-end phone → codex phone. Built by CheckPhoneMapping: an explicit entry from a mapping
/// file, else the identity where the codex has the phone (exactly, or after
/// codex::NormalisePhoneName when that keeps the viseme class: Japanese "N" never becomes "n"),
/// else a documented fallback: another phone of the same viseme class (codex::VisemeClass, the
/// front end's language for its phone, the codex's provenance language for its phones) that
/// the codex has, the first of a fixed preference list of similar phones (phone_mapping.cpp:
/// zh → sh jh ch, a: → a, ny → N y ng, ax → ah eh, oy → ow ao, …), else the first
/// alphabetically; each fallback is reported.
struct PhoneMapping {
  std::map<std::string, std::string> map;     // every inventory phone
  std::vector<std::string> fallbacks;         // "zh → sh (same viseme class)" for the record
  const std::string& Map(const std::string& front_end_phone) const;  // InputError if unmapped
};

/// Reads an optional mapping file (JSON object {"front-end phone": "codex phone", …}; empty path:
/// none) and checks the whole inventory of `language` against the codex. Throws InputError
/// naming the codex and the phone when a phone has no mapping and no same-class fallback;
/// InputError naming the file and the key when the file maps to a phone the codex lacks, maps a
/// key that is not a phone of the front end, or is not a JSON object of strings.
PhoneMapping CheckPhoneMapping(const codex::Codex& codex, const std::string& codex_name, frontend::Language language,
                               const std::string& mapping_file = "");

}  // namespace viaface::synth
