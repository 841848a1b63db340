// Small text helpers for messages: lists, numbers, and "did you mean" suggestions.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace rowtrace {

// "a, b, c".
std::string Join(const std::vector<std::string>& items);

// The Levenshtein distance between two words.
size_t EditDistance(std::string_view a, std::string_view b);

// "; did you mean 'x'?" when one candidate is close to `word`, else "".
std::string Suggest(std::string_view word, const std::vector<std::string>& candidates);

// A number as %g prints it.
std::string FormatNumber(double v);

}  // namespace rowtrace
