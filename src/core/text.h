// Small text helpers for messages: lists, numbers, "did you mean" suggestions, and the
// words and lines of the programs rowtrace runs (ffmpeg, python3).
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

// A word for sh -c: in single quotes, each quote inside closed, escaped and reopened.
std::string ShellQuoted(const std::string& s);

// The first line of file `path` with anything but blanks in it, without trailing blanks
// (a program's stderr, for a one-line message); empty if none or unreadable.
std::string FirstLineOf(const std::string& path);

// `text` as Quoted shows it (printable, at most 60 bytes), without the quotes.
std::string Printable(std::string_view text);

}  // namespace rowtrace
