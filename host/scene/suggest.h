// suggest.h — "did you mean X?" for a misspelt directive or parameter name.
//
// Why: pbrt scenes are typed by hand; "unknown directive 'Shpae'" leaves the
// user to spot the transposition, while naming the closest known word does not.
// Only a close match is suggested, so an unrelated word gets no guess.
#pragma once

#include <string>
#include <vector>

namespace kdar {

// Edit distance with adjacent transpositions (optimal string alignment),
// comparing case-insensitively: "Shpae"/"Shape" and "worldbegin"/"WorldBegin"
// are close.
int editDistance(const std::string& a, const std::string& b);

// The candidate closest to `word` when it is close: at most 1 edit for words
// up to 5 characters, 2 up to 8, 3 beyond; "" otherwise (or when `word` itself
// is a candidate). Ties go to the first candidate.
std::string closestName(const std::string& word, const std::vector<std::string>& candidates);

// " (did you mean 'X'?)" or "".
std::string didYouMean(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace kdar
