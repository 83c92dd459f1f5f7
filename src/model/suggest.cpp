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
  int best_kin = -1;
  const std::string w = lower(word);
  // on a tie, the name that begins with the word (or the word with it), then
  // one with its first letter: T on a nomoto2 ship is T1, not K
  auto kin = [&](const std::string& l) {
    if (l.rfind(w, 0) == 0 || w.rfind(l, 0) == 0) return 2;
    return !l.empty() && !w.empty() && l[0] == w[0] ? 1 : 0;
  };
  for (const auto& n : names) {
    if (n == word) continue;
    const std::string l = lower(n);
    const size_t e = l == w ? 1 : edit_distance(w, l);
    const int k = kin(l);
    if (e < d || (e == d && k > best_kin)) d = e, best = n, best_kin = k;
  }
  return best;
}

std::string did_you_mean(const std::string& word, const std::vector<std::string>& names) {
  const std::string c = closest_name(word, names);
  return c.empty() ? std::string() : "did you mean '" + c + "'? ";
}

}  // namespace nomoto
