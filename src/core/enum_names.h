// One table type for an enum's names. Specialise EnumNames<E> with the table
//   static constexpr std::pair<E, std::string_view> kTable[] = {{E::kA, "a"}, ...};
// and every enum reads the same way: NameOf for messages and reports, FromName for options
// and files, IsNamed for a value read from bytes (the scene's wire), NameChoices for the
// message that lists what an option takes.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace rowtrace {

template <typename E>
struct EnumNames;

template <typename E>
constexpr std::string_view NameOf(E value) {
  for (const auto& [v, name] : EnumNames<E>::kTable)
    if (v == value) return name;
  return "?";
}

template <typename E>
constexpr bool IsNamed(E value) {
  for (const auto& entry : EnumNames<E>::kTable)
    if (entry.first == value) return true;
  return false;
}

template <typename E>
constexpr std::optional<E> FromName(std::string_view name) {
  for (const auto& [v, n] : EnumNames<E>::kTable)
    if (n == name) return v;
  return std::nullopt;
}

// "paper, interleaved or dynamic".
template <typename E>
std::string NameChoices() {
  std::string out;
  const auto& table = EnumNames<E>::kTable;
  const size_t n = std::size(table);
  for (size_t i = 0; i < n; ++i) {
    if (i > 0) out += i + 1 == n ? " or " : ", ";
    out += table[i].second;
  }
  return out;
}

}  // namespace rowtrace
