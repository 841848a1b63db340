#include "core/error.h"

#include <algorithm>
#include <cstdio>

namespace rowtrace {

std::string FileLoc::ToString() const {
  std::string s = file.empty() ? std::string("<input>") : file;
  if (line > 0) {
    s.append(":").append(std::to_string(line));
    if (column > 0) s.append(":").append(std::to_string(column));
  }
  return s;
}

namespace {

// Length of the well-formed UTF-8 sequence at text[i], or 0 if there is none.
size_t Utf8Length(std::string_view text, size_t i) {
  const auto c = static_cast<unsigned char>(text[i]);
  const size_t n = c >= 0xf0 && c <= 0xf4 ? 4 : c >= 0xe0 ? 3 : c >= 0xc2 ? 2 : 0;
  if (n == 0 || c > 0xf4 || i + n > text.size()) return 0;
  for (size_t k = 1; k < n; ++k)
    if ((static_cast<unsigned char>(text[i + k]) & 0xc0) != 0x80) return 0;
  return n;
}

}  // namespace

std::string Quoted(std::string_view text) {
  constexpr size_t kMost = 60;
  std::string out = "'";
  size_t i = 0;
  while (i < text.size() && i < kMost) {
    const auto c = static_cast<unsigned char>(text[i]);
    size_t n = c >= 0x20 && c < 0x7f ? 1 : c >= 0x80 ? Utf8Length(text, i) : 0;
    if (n > 0 && i + n <= kMost) {
      out.append(text.substr(i, n));
      i += n;
    } else if (n > 0) {
      break;  // a character that does not fit whole
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
      ++i;
    }
  }
  if (i < text.size()) out += "...";
  return out + "'";
}

}  // namespace rowtrace
