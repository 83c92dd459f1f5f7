#pragma once
/// "Did you mean": the nearest known name to a misspelled one, for every
/// message that refuses a name (a model part, a ship file key, a verb, an
/// option). One home for the rule, so every refusal suggests alike.

#include <string>
#include <vector>

namespace nomoto {

/// Levenshtein distance (insertions, deletions, substitutions).
size_t edit_distance(const std::string& a, const std::string& b);

/// The closest of `names` to `word`, if close enough to be a typo (within
/// max(2, |word|/3) edits, case-insensitive; a case-only difference counts
/// as one edit); "" if none is. Of names equally close, the one that begins
/// with the word (or that the word begins with), then one with its first letter.
std::string closest_name(const std::string& word, const std::vector<std::string>& names);

/// "did you mean 'X'? " for the closest name, or "".
std::string did_you_mean(const std::string& word, const std::vector<std::string>& names);

}  // namespace nomoto
