#include "cli/number_options.h"

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <functional>

#include "core/error.h"
#include "core/numbers.h"

namespace rowtrace {
namespace {

std::string Real(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

// A usage error leaves through CLI11's parse, which main prints as one line with exit 2,
// as it does CLI11's own.
CLI::Option* AddChecked(CLI::App& app, const std::string& name, const std::string& description,
                        const char* type, const std::string& range,
                        std::function<void(const std::string&)> assign) {
  return app
      .add_option_function<std::string>(
          name,
          [assign = std::move(assign)](const std::string& text) {
            try {
              assign(text);
            } catch (const UsageError& e) {
              throw CLI::ValidationError(e.what());
            }
          },
          description + " [" + range + "]")
      ->type_name(type);
}

}  // namespace

CLI::Option* AddFileOption(CLI::App& app, const std::string& name, std::string& value,
                           const std::string& description) {
  const std::string shown = name.substr(name.rfind(',') + 1);  // "-o,--output": --output
  return app
      .add_option_function<std::string>(
          name,
          [&value, shown](const std::string& text) {
            if (text.empty()) throw CLI::ValidationError(shown + ": an empty file name");
            value = text;
          },
          description)
      ->type_name("FILE");
}

namespace {

template <class Whole>
std::string WholeRange(Whole lo, Whole hi) {
  return std::to_string(lo) + " to " + std::to_string(hi);
}
std::string RealRange(double lo, double hi, bool lo_open) {
  return (lo_open ? "above " : "") + Real(lo) + " to " + Real(hi);
}

}  // namespace

int64_t ParseWholeNumber(const std::string& option, const std::string& text, int64_t lo,
                         int64_t hi) {
  const std::string want = option + ": expected a whole number from " + std::to_string(lo) +
                           " to " + std::to_string(hi) + ", not '" + text + "'";
  int64_t value = 0;
  if (!ParseInt(text, &value) || value < lo || value > hi) throw UsageError(want);
  return value;
}

double ParseRealNumber(const std::string& option, const std::string& text, double lo, double hi,
                       bool lo_open) {
  const std::string want =
      option + ": expected a number " +
      (lo_open ? "greater than " + Real(lo) + " and up to " : "from " + Real(lo) + " to ") +
      Real(hi) + ", not '" + text + "'";
  double value = 0;
  if (!ParseDouble(text, &value) || value > hi || (lo_open ? value <= lo : value < lo))
    throw UsageError(want);
  return value;
}

CLI::Option* AddWholeOption(CLI::App& app, const std::string& name, int& value, int lo, int hi,
                            const std::string& description) {
  return AddChecked(app, name, description, "INT", WholeRange(lo, hi),
                    [&value, name, lo, hi](const std::string& text) {
                      value = static_cast<int>(ParseWholeNumber(name, text, lo, hi));
                    })
      ->default_str(std::to_string(value));
}

CLI::Option* AddWholeOption(CLI::App& app, const std::string& name, std::optional<int>& value,
                            int lo, int hi, const std::string& description) {
  return AddChecked(app, name, description, "INT", WholeRange(lo, hi),
                    [&value, name, lo, hi](const std::string& text) {
                      value = static_cast<int>(ParseWholeNumber(name, text, lo, hi));
                    });
}

CLI::Option* AddWholeOption(CLI::App& app, const std::string& name, uint64_t& value, uint64_t lo,
                            uint64_t hi, const std::string& description) {
  return AddChecked(app, name, description, "UINT", WholeRange(lo, hi),
                    [&value, name, lo, hi](const std::string& text) {
                      value = static_cast<uint64_t>(ParseWholeNumber(
                          name, text, static_cast<int64_t>(lo), static_cast<int64_t>(hi)));
                    })
      ->default_str(std::to_string(value));
}

CLI::Option* AddRealOption(CLI::App& app, const std::string& name, double& value, double lo,
                           double hi, bool lo_open, const std::string& description) {
  return AddChecked(app, name, description, "NUMBER", RealRange(lo, hi, lo_open),
                    [&value, name, lo, hi, lo_open](const std::string& text) {
                      value = ParseRealNumber(name, text, lo, hi, lo_open);
                    })
      ->default_str(Real(value));
}

CLI::Option* AddRealOption(CLI::App& app, const std::string& name, std::optional<double>& value,
                           double lo, double hi, bool lo_open, const std::string& description) {
  return AddChecked(app, name, description, "NUMBER", RealRange(lo, hi, lo_open),
                    [&value, name, lo, hi, lo_open](const std::string& text) {
                      value = ParseRealNumber(name, text, lo, hi, lo_open);
                    });
}

}  // namespace rowtrace
