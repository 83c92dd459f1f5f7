#include "nomoto/model/suggest.hpp"

#include <algorithm>
#include <cctype>

namespace nomoto {

size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

namespace {
std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}
}  // namespace

std::string closest_name(const std::string& word, const std::vector<std::string>& names) {
  std::string best;
  size_t d = std::max<size_t>(2, word.size() / 3) + 1;
  const std::string w = lower(word);
  for (const auto& n : names) {
    if (n == word) continue;
    const std::string l = lower(n);
    const size_t e = l == w ? 1 : edit_distance(w, l);
    if (e < d) d = e, best = n;
  }
  return best;
}

std::string did_you_mean(const std::string& word, const std::vector<std::string>& names) {
  const std::string c = closest_name(word, names);
  return c.empty() ? std::string() : "did you mean '" + c + "'? ";
}

}  // namespace nomoto
