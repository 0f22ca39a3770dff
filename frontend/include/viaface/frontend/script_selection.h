// Recording-script selection: from a pool of candidate sentences, greedily pick the ones that add
// the most not-yet-covered triphones, each triphone weighted by how often it occurs in a reference
// text (a development text, or the pool itself), per phone of the sentence — the greedy
// set-cover method used for CMU ARCTIC and TIMIT-style prompt sets (Black & Lenzo 2001;
// Kominek & Black 2003). `viaface corpus select` is the command around it.
//
// Triphones are consecutive phone triples of flite's transcription within a stretch without a
// pause: "pau" breaks the chain, so "a-b+c" never spans a pause (the same definition as
// `viaface corpus info` and the default corpus's coverage test).
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

namespace viaface::frontend {

/// The triphones of a phone sequence, in order, as "left-centre+right" ("pau" breaks the chain).
std::vector<std::string> Triphones(const std::vector<std::string>& phones);

/// The phones of `text` by flite, with "pau" where flite puts pauses (TranscribeWithFlite).
std::vector<std::string> EnglishPhones(const std::string& text);

/// Triphone counts (token frequencies) of a set of phone sequences.
using TriphoneWeights = std::map<std::string, double>;
TriphoneWeights CountTriphones(const std::vector<std::vector<std::string>>& phone_sequences);

/// Share of the tokens counted in `weights` whose triphone is in `covered` (0 when weights is empty).
double WeightedCoverage(const TriphoneWeights& weights, const std::vector<std::string>& covered);

/// Splits prose into sentences: paragraphs are joined, then split after '.', '?' or '!' (closing
/// quotes and brackets kept) when the next word starts with a capital letter, a quote or a digit;
/// common abbreviations (Mr. Mrs. Dr. St. …) and single initials do not end a sentence.
std::vector<std::string> SplitSentences(const std::string& text);

/// A pool file as candidate sentences. A file is read as prose (SplitSentences) unless at least three quarters of its
/// non-empty lines each hold one sentence, in which case every line is one candidate.
/// Lines starting with '#' are comments. A Project Gutenberg file is cut to the text between its
/// "*** START OF" and "*** END OF" lines. Throws InputError for a file that cannot be read.
std::vector<std::string> ReadCandidateSentences(const std::string& path);

/// The leading '#' comment block of a file (without the '#'), e.g. a pool file's provenance.
std::vector<std::string> LeadingComments(const std::string& path);

/// Number of words (runs of letters, digits and apostrophes).
int WordCount(const std::string& sentence);

/// Whether a sentence is speakable as a prompt: `min_words`–`max_words` words, starts with a
/// capital letter, ends with '.', '?' or '!' (a closing quote may follow), and has no digits, no
/// all-capital words (other than "I", "A", "O" and "OK"), no brackets, underscores, asterisks,
/// slashes, '@', '#', '&' or footnote marks, no dash pairs, and only ASCII letters.
bool IsSpeakable(const std::string& sentence, int min_words, int max_words);

/// A sentence, its text normalised for duplicate detection: lower case, letters and digits only,
/// single spaces.
std::string NormalisedSentence(const std::string& sentence);

struct Candidate {
  std::string text;
  std::vector<std::string> phones;  // flite's, pauses included
};

struct ScriptSelectionOptions {
  /// Stop when the script (kept + selected sentences) has this many sentences; 0: no limit.
  int count = 0;
  /// Stop as soon as the weighted coverage reaches this share (0–1); 0: no target (with neither
  /// limit, selection goes on while some candidate still adds weighted coverage).
  double target_coverage = 0;
  /// Divide a candidate's gain by its phone count (short, dense sentences win); false: raw gain.
  bool normalise_by_length = true;
  /// Called after each selected sentence with (sentences in the script, coverage).
  std::function<void(int, double)> progress;
};

struct ScriptSelection {
  std::vector<int> selected;       // indices into the candidates, in the greedy order
  std::vector<double> coverage;    // weighted coverage after each selected sentence
  double kept_coverage = 0;        // coverage of the kept sentences alone
  double final_coverage = 0;       // after the last selected sentence
  int kept_triphone_types = 0, final_triphone_types = 0;  // distinct triphones covered
  bool target_reached = false;
};

/// The greedy selection. `kept` are sentences already in the script (their triphones count as
/// covered from the start). At each step the candidate with the largest gain — the summed weight
/// of its distinct triphones not yet covered, divided by its phone count when normalising — is
/// taken; ties go to the lower index, so the result depends only on the inputs. Candidates with no
/// gain are never taken: selection stops when none is left, at `count`, or at `target_coverage`.
/// (Lazy evaluation: a gain can only shrink as coverage grows, so stale gains are upper bounds.)
ScriptSelection SelectScript(const std::vector<Candidate>& candidates, const std::vector<Candidate>& kept,
                             const TriphoneWeights& weights, const ScriptSelectionOptions& options = {});

}  // namespace viaface::frontend
