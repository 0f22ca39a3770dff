// Viseme classes: phones grouped by what the lips and jaw do, so unit selection can back off
// from an exact triphone to contexts that look the same on the face.
#pragma once

#include <string>
#include <string_view>

namespace viaface::codex {

/// The viseme class of a phone of either front end (flite's lower-case ARPAbet, e.g. "p", "aa",
/// "pau"; the Japanese front end's phonemes, e.g. "p", "a:", "ky", "N", "Q"). Classes:
///   "silence"      pau sil sp h# and the utterance edge "#"
///   "bilabial"     p b m (ja: also py by my)
///   "labiodental"  f v (ja f, ɸ, grouped here: lips narrowed)
///   "dental"       th dh
///   "alveolar"     t d n s z l (ja: also ts r)
///   "postalveolar" sh zh ch jh (ja sh ch j)
///   "rounded"      w r er (English r and er are rounded), ja w
///   "dorsal"       k g ng y hh (ja k g h y ky gy hy ny ry N Q)
///   "open"         aa ae ah ay aw (ja a a:)
///   "mid"          eh ey (ja e e:)
///   "close"        iy ih (ja i i:)
///   "round-vowel"  uw uh ow oy ao (ja o o: u u:)
/// A phone not listed is its own class (the phone itself), so it only matches itself.
/// Stress digits (ARPAbet "AA1") and case are ignored.
std::string VisemeClass(std::string_view phone);

/// Whether the phone is a pause ("pau", "sil", "sp", "h#", or the edge "#").
bool IsSilencePhone(std::string_view phone);

}  // namespace viaface::codex
