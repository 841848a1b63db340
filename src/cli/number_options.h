// Numeric command-line options that take exactly the values their help promises. A value
// out of range, a non-number, trailing characters or an empty string is a usage error
// naming the option; an optional one left off stays unset, so no sentinel value such as
// 0 or -1 can be given by hand to mean "the default".
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "core/error.h"

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace rowtrace {

// Strict parsers behind the options, for tests. Each throws UsageError naming `option`.
int64_t ParseWholeNumber(const std::string& option, const std::string& text, int64_t lo,
                         int64_t hi);
// `lo_open` excludes `lo` itself ("greater than 0").
double ParseRealNumber(const std::string& option, const std::string& text, double lo, double hi,
                       bool lo_open);

// Runs `parse` on an option's text: the UsageError of a library parser, which speaks of the
// value alone, is reported as the option's ("--schedule: expected ...").
template <class Parse>
auto ParseOptionText(const std::string& option, Parse&& parse) -> decltype(parse()) {
  try {
    return parse();
  } catch (const UsageError& e) {
    throw UsageError(option + ": " + e.what());
  }
}

CLI::Option* AddWholeOption(CLI::App& app, const std::string& name, int& value, int lo, int hi,
                            const std::string& description);
CLI::Option* AddWholeOption(CLI::App& app, const std::string& name, std::optional<int>& value,
                            int lo, int hi, const std::string& description);
CLI::Option* AddWholeOption(CLI::App& app, const std::string& name, uint64_t& value, uint64_t lo,
                            uint64_t hi, const std::string& description);
CLI::Option* AddRealOption(CLI::App& app, const std::string& name, double& value, double lo,
                           double hi, bool lo_open, const std::string& description);
CLI::Option* AddRealOption(CLI::App& app, const std::string& name, std::optional<double>& value,
                           double lo, double hi, bool lo_open, const std::string& description);

// A file name option: given, it may not be empty (`-o "$OUT"` with OUT unset would
// otherwise fall back to the default silently).
CLI::Option* AddFileOption(CLI::App& app, const std::string& name, std::string& value,
                           const std::string& description);

}  // namespace rowtrace
