// "Did you mean ...?" for configuration and deployment files: the known key closest to a misspelt one.
#pragma once

#include <string>
#include <vector>

namespace mrlc {

/// Levenshtein distance: insertions, deletions and substitutions of single characters.
std::size_t edit_distance(const std::string& a, const std::string& b);

/// The candidate closest to `wanted`, or "" when none is within max(2, |wanted| / 3) edits, i.e. close
/// enough to be a plausible misspelling.
std::string closest_match(const std::string& wanted, const std::vector<std::string>& candidates);

}  // namespace mrlc
