// suggest.cpp — see suggest.h.
#include "scene/suggest.h"

#include <algorithm>
#include <cctype>

namespace kdar {

int editDistance(const std::string& a0, const std::string& b0) {
    std::string a = a0, b = b0;
    for (char& c : a) c = char(std::tolower(static_cast<unsigned char>(c)));
    for (char& c : b) c = char(std::tolower(static_cast<unsigned char>(c)));
    const size_t n = a.size(), m = b.size();
    // Three rows: the transposition looks two rows back.
    std::vector<int> prev2(m + 1), prev(m + 1), cur(m + 1);
    for (size_t j = 0; j <= m; ++j) prev[j] = int(j);
    for (size_t i = 1; i <= n; ++i) {
        cur[0] = int(i);
        for (size_t j = 1; j <= m; ++j) {
            const int cost = a[i - 1] == b[j - 1] ? 0 : 1;
            cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + cost});
            if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
                cur[j] = std::min(cur[j], prev2[j - 2] + 1);
        }
        std::swap(prev2, prev);
        std::swap(prev, cur);
    }
    return prev[m];
}

std::string closestName(const std::string& word, const std::vector<std::string>& candidates) {
    // Long words are unbounded input (a scene can hold a megabyte token): no guess.
    if (word.empty() || word.size() > 64) return "";
    const int allowed = word.size() <= 5 ? 1 : word.size() <= 8 ? 2 : 3;
    std::string best;
    int bestDistance = allowed + 1;
    for (const std::string& c : candidates) {
        if (c == word) return "";
        const int d = editDistance(word, c);
        if (d < bestDistance) {
            bestDistance = d;
            best = c;
        }
    }
    return best;
}

std::string didYouMean(const std::string& word, const std::vector<std::string>& candidates) {
    const std::string c = closestName(word, candidates);
    return c.empty() ? "" : " (did you mean '" + c + "'?)";
}

}  // namespace kdar
