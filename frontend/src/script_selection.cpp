#include "viaface/frontend/script_selection.h"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <queue>
#include <set>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

#include "viaface/base/error.h"
#include "viaface/frontend/flite_speech.h"

namespace viaface::frontend {
namespace {



std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot open the file");
  std::stringstream s;
  s << in.rdbuf();
  if (in.bad()) throw InputError(path, "", "cannot read the file");
  return s.str();
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::string line;
  std::istringstream in(text);
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(line);
  }
  return lines;
}

std::string Trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

bool IsClosing(char c) { return c == '"' || c == '\'' || c == ')' || c == ']'; }

// The word that ends at position `end` (exclusive), letters only.
std::string WordBefore(const std::string& s, std::size_t end) {
  std::size_t b = end;
  while (b > 0 && std::isalpha(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(b, end - b);
}

bool IsAbbreviation(const std::string& word) {
  static const std::set<std::string> kAbbreviations = {"Mr", "Mrs", "Ms", "Dr", "St", "Prof", "Rev", "Capt",
                                                       "Col", "Gen", "Lt", "Sr", "Jr", "Mt", "vs", "etc",
                                                       "e", "i", "g"};
  if (word.size() == 1 && std::isupper(static_cast<unsigned char>(word[0]))) return true;  // an initial
  return kAbbreviations.count(word) > 0;
}

}  // namespace

std::vector<std::string> Triphones(const std::vector<std::string>& phones) {
  std::vector<std::string> triphones;
  std::size_t run = 0;  // phones since the last pause
  for (std::size_t i = 0; i < phones.size(); ++i) {
    if (phones[i] == "pau") {
      run = 0;
      continue;
    }
    if (++run >= 3) triphones.push_back(phones[i - 2] + "-" + phones[i - 1] + "+" + phones[i]);
  }
  return triphones;
}

std::vector<std::string> EnglishPhones(const std::string& text) { return TranscribeWithFlite(text); }

TriphoneWeights CountTriphones(const std::vector<std::vector<std::string>>& phone_sequences) {
  TriphoneWeights weights;
  for (const auto& phones : phone_sequences)
    for (const std::string& t : Triphones(phones)) weights[t] += 1;
  return weights;
}

double WeightedCoverage(const TriphoneWeights& weights, const std::vector<std::string>& covered) {
  const std::unordered_set<std::string> set(covered.begin(), covered.end());
  double total = 0, hit = 0;
  for (const auto& [t, w] : weights) {
    total += w;
    if (set.count(t)) hit += w;
  }
  return total > 0 ? hit / total : 0;
}

std::vector<std::string> SplitSentences(const std::string& text) {
  // Paragraphs (blank-line separated) joined into one line each.
  std::vector<std::string> paragraphs;
  std::string current;
  for (const std::string& raw : Lines(text)) {
    const std::string line = Trim(raw);
    if (line.empty()) {
      if (!current.empty()) paragraphs.push_back(current);
      current.clear();
      continue;
    }
    if (!current.empty()) current += ' ';
    current += line;
  }
  if (!current.empty()) paragraphs.push_back(current);

  std::vector<std::string> sentences;
  for (const std::string& p : paragraphs) {
    std::size_t start = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const char c = p[i];
      if (c != '.' && c != '?' && c != '!') continue;
      std::size_t end = i + 1;  // one past the sentence's last character
      while (end < p.size() && (p[end] == '.' || p[end] == '?' || p[end] == '!')) ++end;
      while (end < p.size() && IsClosing(p[end])) ++end;
      if (end < p.size() && p[end] != ' ') continue;  // "3.5", "e.g.x"
      std::size_t next = end;
      while (next < p.size() && p[next] == ' ') ++next;
      if (next < p.size()) {
        const unsigned char n = static_cast<unsigned char>(p[next]);
        if (!(std::isupper(n) || std::isdigit(n) || p[next] == '"' || p[next] == '\'')) continue;
        if (c == '.' && IsAbbreviation(WordBefore(p, i))) continue;
      }
      const std::string sentence = Trim(p.substr(start, end - start));
      if (!sentence.empty()) sentences.push_back(sentence);
      start = next;
      i = end - 1;
    }
    const std::string rest = Trim(p.substr(std::min(start, p.size())));
    if (!rest.empty()) sentences.push_back(rest);
  }
  return sentences;
}

std::vector<std::string> LeadingComments(const std::string& path) {
  std::vector<std::string> comments;
  for (const std::string& line : Lines(ReadFile(path))) {
    if (line.empty() || line[0] != '#') break;
    comments.push_back(Trim(line.substr(1)));
  }
  return comments;
}

std::vector<std::string> ReadCandidateSentences(const std::string& path) {
  std::vector<std::string> lines = Lines(ReadFile(path));
  // Project Gutenberg: only the text between the START and END markers.
  std::size_t first = 0, last = lines.size();
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].rfind("*** START OF", 0) == 0 && first == 0) first = i + 1;
    if (lines[i].rfind("*** END OF", 0) == 0) last = std::min(last, i);
  }
  std::vector<std::string> body;
  for (std::size_t i = first; i < last; ++i)
    if (lines[i].empty() || lines[i][0] != '#') body.push_back(lines[i]);

  int non_empty = 0, one_sentence = 0;
  for (const std::string& line : body) {
    const std::string t = Trim(line);
    if (t.empty()) continue;
    ++non_empty;
    const auto parts = SplitSentences(t);
    const char end = t.back();
    one_sentence += parts.size() == 1 && (end == '.' || end == '?' || end == '!' || IsClosing(end));
  }
  std::vector<std::string> sentences;
  if (non_empty > 0 && one_sentence * 4 >= non_empty * 3) {
    for (const std::string& line : body)
      if (const std::string t = Trim(line); !t.empty()) sentences.push_back(t);
    return sentences;
  }
  std::string joined;
  for (const std::string& line : body) joined += line + "\n";
  return SplitSentences(joined);
}

int WordCount(const std::string& sentence) {
  int words = 0;
  bool in_word = false;
  for (char c : sentence) {
    const bool part = std::isalnum(static_cast<unsigned char>(c)) || c == '\'';
    if (part && !in_word) ++words;
    in_word = part;
  }
  return words;
}

bool IsSpeakable(const std::string& sentence, int min_words, int max_words) {
  const int words = WordCount(sentence);
  if (words < min_words || words > max_words) return false;
  if (sentence.empty() || !std::isupper(static_cast<unsigned char>(sentence[0]))) return false;
  std::size_t end = sentence.size();
  while (end > 0 && IsClosing(sentence[end - 1])) --end;
  if (end == 0 || (sentence[end - 1] != '.' && sentence[end - 1] != '?' && sentence[end - 1] != '!')) return false;
  if (sentence.find("--") != std::string::npos) return false;
  for (char c : sentence) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (u >= 0x80 || std::isdigit(u)) return false;
    if (std::string_view("()[]{}_*/\\@#&<>|=+^~$%").find(c) != std::string_view::npos) return false;
  }
  // All-capital words (shouting, acronyms, headings).
  std::string word;
  for (std::size_t i = 0; i <= sentence.size(); ++i) {
    const char c = i < sentence.size() ? sentence[i] : ' ';
    if (std::isalpha(static_cast<unsigned char>(c))) {
      word += c;
      continue;
    }
    if (word.size() >= 2 && word != "OK" &&
        std::all_of(word.begin(), word.end(), [](char x) { return std::isupper(static_cast<unsigned char>(x)); }))
      return false;
    word.clear();
  }
  return true;
}

std::string NormalisedSentence(const std::string& sentence) {
  std::string out;
  bool space = false;
  for (char c : sentence) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (std::isalnum(u)) {
      if (space && !out.empty()) out += ' ';
      out += static_cast<char>(std::tolower(u));
      space = false;
    } else if (c != '\'') {
      space = true;
    }
  }
  return out;
}

ScriptSelection SelectScript(const std::vector<Candidate>& candidates, const std::vector<Candidate>& kept,
                             const TriphoneWeights& weights, const ScriptSelectionOptions& options) {
  // Triphones as integers; only weighted ones matter for the gain.
  std::unordered_map<std::string, int> ids;
  std::vector<double> weight;
  double total = 0;
  for (const auto& [t, w] : weights) {
    ids.emplace(t, static_cast<int>(weight.size()));
    weight.push_back(w);
    total += w;
  }
  std::vector<char> covered(weight.size(), 0);
  std::unordered_set<std::string> covered_types;  // all triphones in the script, weighted or not
  double covered_weight = 0;
  const auto cover = [&](const Candidate& c) {
    for (const std::string& t : Triphones(c.phones)) {
      covered_types.insert(t);
      const auto it = ids.find(t);
      if (it != ids.end() && !covered[it->second]) {
        covered[it->second] = 1;
        covered_weight += weight[it->second];
      }
    }
  };
  for (const Candidate& c : kept) cover(c);

  ScriptSelection result;
  const auto coverage = [&] { return total > 0 ? covered_weight / total : 0.0; };
  result.kept_coverage = coverage();
  result.kept_triphone_types = static_cast<int>(covered_types.size());
  int script_size = static_cast<int>(kept.size());

  // Each candidate's distinct weighted triphones and its length.
  std::vector<std::vector<int>> members(candidates.size());
  std::vector<double> length(candidates.size(), 1);
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    std::set<int> distinct;
    for (const std::string& t : Triphones(candidates[i].phones))
      if (const auto it = ids.find(t); it != ids.end()) distinct.insert(it->second);
    members[i].assign(distinct.begin(), distinct.end());
    int phones = 0;
    for (const std::string& p : candidates[i].phones) phones += p != "pau";
    length[i] = options.normalise_by_length ? std::max(phones, 1) : 1;
  }
  const auto gain = [&](int i) {
    double g = 0;
    for (int t : members[i])
      if (!covered[t]) g += weight[t];
    return g / length[i];
  };
  // Max-heap on (gain, lower index first).
  struct Entry {
    double gain;
    int index;
  };
  const auto less = [](const Entry& a, const Entry& b) {
    return a.gain < b.gain || (a.gain == b.gain && a.index > b.index);
  };
  std::priority_queue<Entry, std::vector<Entry>, decltype(less)> heap(less);
  for (std::size_t i = 0; i < candidates.size(); ++i)
    if (const double g = gain(static_cast<int>(i)); g > 0) heap.push({g, static_cast<int>(i)});

  const auto done = [&] {
    if (options.target_coverage > 0 && coverage() >= options.target_coverage) return true;
    return options.count > 0 && script_size >= options.count;
  };
  while (!heap.empty() && !done()) {
    Entry top = heap.top();
    heap.pop();
    top.gain = gain(top.index);
    if (top.gain <= 0) continue;
    if (!heap.empty() && less(top, heap.top())) {  // stale: another may be better now
      heap.push(top);
      continue;
    }
    cover(candidates[top.index]);
    ++script_size;
    result.selected.push_back(top.index);
    result.coverage.push_back(coverage());
    if (options.progress) options.progress(script_size, coverage());
  }
  result.final_coverage = coverage();
  result.final_triphone_types = static_cast<int>(covered_types.size());
  result.target_reached = options.target_coverage > 0 && coverage() >= options.target_coverage;
  return result;
}

}  // namespace viaface::frontend
