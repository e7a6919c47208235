// Rule-based parser of relational requests; see ParseRelational in
// relational.h for the phrasings it accepts.
#include <algorithm>
#include <cctype>
#include <string>
#include <vector>

#include "robohop/queries/relational.h"

namespace robohop {
namespace {

using Words = std::vector<std::string>;

// Lower-case words; every character other than a letter, digit, apostrophe or
// hyphen separates words (so trailing punctuation disappears).
Words Tokenize(const std::string& sentence) {
  Words words;
  std::string word;
  for (char raw : sentence) {
    const unsigned char c = static_cast<unsigned char>(raw);
    if (std::isalnum(c) || c == '\'' || c == '-' || c >= 0x80) {
      word.push_back(static_cast<char>(std::tolower(c)));
    } else if (!word.empty()) {
      words.push_back(word);
      word.clear();
    }
  }
  if (!word.empty()) words.push_back(word);
  return words;
}

bool MatchAt(const Words& words, std::size_t pos, const Words& phrase) {
  if (pos + phrase.size() > words.size()) return false;
  return std::equal(phrase.begin(), phrase.end(), words.begin() + static_cast<std::ptrdiff_t>(pos));
}

// Phrase lists, each sorted longest first so the longest match wins.
std::vector<Words> SortedLongestFirst(std::vector<Words> list) {
  std::stable_sort(list.begin(), list.end(),
                   [](const Words& a, const Words& b) { return a.size() > b.size(); });
  return list;
}

const std::vector<Words>& LeadingPhrases() {
  static const std::vector<Words> list = SortedLongestFirst({
      {"please"}, {"can", "you"}, {"could", "you"}, {"find", "me"}, {"find"}, {"locate"},
      {"go", "to"}, {"take", "me", "to"}, {"show", "me"}, {"where", "is"}, {"where", "are"},
      {"where's"}, {"navigate", "to"}, {"look", "for"}, {"search", "for"}, {"get", "me", "to"},
      {"bring", "me", "to"}, {"i", "want", "to", "go", "to"}, {"i", "need", "to", "go", "to"},
      {"i", "want"}, {"i", "need"}, {"head", "to"}, {"walk", "to"}, {"move", "to"},
      {"a"}, {"an"}, {"the"},
  });
  return list;
}

const std::vector<Words>& Relations() {
  static const std::vector<Words> list = SortedLongestFirst({
      {"in", "front", "of"}, {"on", "top", "of"}, {"next", "to"}, {"close", "to"},
      {"closest", "to"}, {"nearest", "to"}, {"near", "to"}, {"adjacent", "to"},
      {"across", "from"}, {"opposite", "to"}, {"opposite"}, {"near"}, {"nearest"},
      {"closest"}, {"beside"}, {"by"}, {"behind"}, {"on"}, {"under"}, {"beneath"},
      {"below"}, {"above"},
  });
  return list;
}

const std::vector<Words>& TrailingFillers() {
  static const std::vector<Words> list = SortedLongestFirst({
      {"that", "is"}, {"which", "is"}, {"that", "are"}, {"which", "are"}, {"that's"},
      {"is"}, {"are"}, {"located"}, {"that", "is", "located"}, {"which", "is", "located"},
  });
  return list;
}

bool IsArticle(const std::string& w) { return w == "a" || w == "an" || w == "the"; }

// Drops leading verbs/articles of `words` until none is left at the front.
void StripLeading(Words& words) {
  for (bool changed = true; changed;) {
    changed = false;
    for (const Words& p : LeadingPhrases()) {
      if (MatchAt(words, 0, p) && words.size() > p.size()) {
        words.erase(words.begin(), words.begin() + static_cast<std::ptrdiff_t>(p.size()));
        changed = true;
        break;
      }
    }
  }
}

void StripArticles(Words& words) {
  while (!words.empty() && IsArticle(words.front())) words.erase(words.begin());
}

void StripTrailingFillers(Words& words) {
  for (bool changed = true; changed;) {
    changed = false;
    for (const Words& p : TrailingFillers()) {
      if (p.size() <= words.size() && MatchAt(words, words.size() - p.size(), p)) {
        words.resize(words.size() - p.size());
        changed = true;
        break;
      }
    }
  }
}

std::string Join(const Words& words) {
  std::string out;
  for (const std::string& w : words) {
    if (!out.empty()) out.push_back(' ');
    out += w;
  }
  return out;
}

}  // namespace

std::optional<RelationalQuery> ParseRelational(const std::string& sentence) {
  Words words = Tokenize(sentence);
  StripLeading(words);
  // "the closest X to Y": a leading superlative makes a bare "to" the relation.
  bool superlative = false;
  if (!words.empty() && (words.front() == "closest" || words.front() == "nearest")) {
    superlative = true;
    words.erase(words.begin());
    StripArticles(words);
  }
  for (std::size_t i = 1; i < words.size(); ++i) {
    const Words* relation = nullptr;
    for (const Words& r : Relations())
      if (MatchAt(words, i, r)) {
        relation = &r;
        break;
      }
    static const Words kTo{"to"};
    if (!relation && superlative && MatchAt(words, i, kTo)) relation = &kTo;
    if (!relation) continue;
    Words target(words.begin(), words.begin() + static_cast<std::ptrdiff_t>(i));
    Words reference(words.begin() + static_cast<std::ptrdiff_t>(i + relation->size()), words.end());
    StripTrailingFillers(target);
    StripArticles(target);
    StripArticles(reference);
    if (target.empty() || reference.empty()) return std::nullopt;
    return RelationalQuery{Join(target), Join(reference)};
  }
  return std::nullopt;
}

}  // namespace robohop
