// The name a user probably meant: for "did you mean" in messages about
// mistyped commands, fields and example names.
#pragma once

#include <algorithm>
#include <string>
#include <vector>

namespace fringe {

// Edits (insert, delete, substitute) from a to b.
inline std::size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

// `; did you mean "render"?` where one of `names` is within two edits of
// `word` (the nearest), else "".
inline std::string DidYouMean(const std::string& word, const std::vector<std::string>& names) {
  std::string nearest;
  std::size_t best = std::string::npos;
  for (const std::string& n : names) {
    if (const std::size_t d = EditDistance(word, n); d < best) {
      best = d;
      nearest = n;
    }
  }
  return best <= 2 ? "; did you mean \"" + nearest + "\"?" : std::string();
}

}  // namespace fringe
