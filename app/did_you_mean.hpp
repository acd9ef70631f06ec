// "Did you mean" for misspelt verbs, options, keys and choice values: the candidate a few
// edits away from what was typed, or one that starts with it.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace roughscan::app {

// Levenshtein distance (insertions, deletions and substitutions of one character).
std::size_t EditDistance(std::string_view a, std::string_view b);

// The candidate closest to `typed`: at most max(2, |typed| / 3) edits away, or starting
// with `typed` (3 characters or more); empty when none is that close.
std::string ClosestMatch(std::string_view typed, const std::vector<std::string>& candidates);

// "; did you mean 'X'?" for the closest match, or "" when there is none.
std::string DidYouMean(std::string_view typed, const std::vector<std::string>& candidates);

}  // namespace roughscan::app
