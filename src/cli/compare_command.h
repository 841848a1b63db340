// `rowtrace compare`: quality of one image against a reference, with pass/fail thresholds.
#pragma once

#include <optional>
#include <string>

namespace CLI {
class App;
}

namespace rowtrace {

struct CompareOptions {
  std::string reference;           // A
  std::string test;                // B
  std::string diff;                // image of the differences; empty writes none
  std::optional<double> min_psnr;  // dB; unset: no threshold
  std::optional<double> min_ssim;
  bool json = false;
};

void AddCompareOptions(CLI::App& app, CompareOptions& options);
// Prints the comparison to stdout. Returns 0, or 1 when a threshold is not met; bad input
// (unreadable file, sizes differ) throws InputError, which exits with 2.
int RunCompare(const CompareOptions& options);

}  // namespace rowtrace
