// `rowtrace compare`: quality of one image against a reference, with pass/fail thresholds.
#pragma once

#include <string>

namespace CLI {
class App;
}

namespace rowtrace {

struct CompareOptions {
  std::string reference;  // A
  std::string test;       // B
  std::string diff;       // image of the differences; empty writes none
  double min_psnr = -1;   // dB; negative: no threshold
  double min_ssim = -2;   // below -1: no threshold
  bool json = false;
};

void AddCompareOptions(CLI::App& app, CompareOptions& options);
// Prints the comparison to stdout. Returns 0, or 1 when a threshold is not met; bad input
// (unreadable file, sizes differ) throws InputError, which exits with 2.
int RunCompare(const CompareOptions& options);

}  // namespace rowtrace
