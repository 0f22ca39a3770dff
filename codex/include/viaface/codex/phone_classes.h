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
///   "mid"          eh ey ax (schwa, mid central: jaw half open, lips neutral) (ja e e:)
///   "close"        iy ih (ja i i:)
///   "round-vowel"  uw uh ow oy ao (ja o o: u u:)
/// A phone not listed is its own class (the phone itself, lower-cased), so it only matches itself.
/// Stress digits (ARPAbet "AA1") and case are ignored, except that "N" and "Q" are looked up
/// as written first: they are the Japanese moraic nasal and geminate (dorsal), not "n" / "q".
/// Both front ends call their rhotic "r": English r is rounded, the Japanese flap is alveolar,
/// so language "ja" (a codex's provenance.language) classes "r" as alveolar; any other language
/// (or none) as rounded.
std::string VisemeClass(std::string_view phone, std::string_view language = "");

/// Whether the phone is a pause ("pau", "sil", "sp", "h#", or the edge "#").
bool IsSilencePhone(std::string_view phone);

}  // namespace viaface::codex
