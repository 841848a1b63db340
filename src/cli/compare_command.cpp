#include "cli/compare_command.h"

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "cli/number_options.h"
#include "core/error.h"
#include "image/image_io.h"
#include "image/metrics.h"

namespace rowtrace {

void AddCompareOptions(CLI::App& app, CompareOptions& o) {
  app.add_option("A", o.reference, "Reference image (.png, .ppm, .pfm or .exr)")->required();
  app.add_option("B", o.test, "Image compared against the reference")->required();
  AddFileOption(app, "--diff", o.diff, "Write |A - B| per channel, scaled by 8, to this image");
  AddRealOption(app, "--min-psnr", o.min_psnr, 0, 1000, false,
                "Fail (exit 1) when PSNR in dB is below this");
  AddRealOption(app, "--min-ssim", o.min_ssim, -1, 1, false,
                "Fail (exit 1) when SSIM is below this");
  app.add_flag("--json", o.json, "Print the result as JSON");
}

int RunCompare(const CompareOptions& o) {
  if (!o.diff.empty()) {
    CheckOutputPath(o.diff);
    for (const std::string& input : {o.reference, o.test})
      if (SameFile(o.diff, input))
        throw UsageError("--diff " + o.diff + ": the same file as the image " + input +
                         " it compares");
  }
  const Image a = ReadImage(o.reference);
  const Image b = ReadImage(o.test);
  // Metrics of NaN or infinite values would be numbers that mean nothing.
  for (const auto& [image, path] : {std::pair{&a, &o.reference}, std::pair{&b, &o.test}})
    for (int y = 0; y < image->height(); ++y)
      for (int x = 0; x < image->width(); ++x)
        if (!image->at(x, y).IsFinite())
          throw InputError(*path + ": pixel (" + std::to_string(x) + ", " + std::to_string(y) +
                           ") is not finite; there is nothing to compare");
  const ImageComparison c = CompareImages(a, b);
  if (!o.diff.empty()) WriteImage(o.diff, DifferenceImage(a, b));

  const bool psnr_ok = !o.min_psnr || c.psnr >= *o.min_psnr;
  const bool ssim_ok = !o.min_ssim || c.ssim >= *o.min_ssim;
  const bool pass = psnr_ok && ssim_ok;
  const uint64_t pixels = static_cast<uint64_t>(c.width) * c.height;
  if (o.json) {
    nlohmann::ordered_json j;
    j["reference"] = o.reference;
    j["test"] = o.test;
    j["width"] = c.width;
    j["height"] = c.height;
    // JSON has no infinity: identical images report a null PSNR and "identical": true.
    if (std::isinf(c.psnr))
      j["psnr"] = nullptr;
    else
      j["psnr"] = c.psnr;
    j["identical"] = c.mse == 0;
    j["ssim"] = c.ssim;
    j["mse"] = c.mse;
    j["max_difference"] = c.max_difference;
    j["pixels_over_8"] = c.pixels_over;
    j["pixels"] = pixels;
    if (o.min_psnr) j["min_psnr"] = *o.min_psnr;
    if (o.min_ssim) j["min_ssim"] = *o.min_ssim;
    j["pass"] = pass;
    std::printf("%s\n", j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace).c_str());
  } else {
    if (std::isinf(c.psnr))
      std::printf("psnr            inf dB (identical)\n");
    else
      std::printf("psnr            %.3f dB\n", c.psnr);
    std::printf("ssim            %.6f\n", c.ssim);
    std::printf("max difference  %d / 255\n", c.max_difference);
    std::printf(
        "pixels over 8   %llu of %llu (%.4f %%)\n", static_cast<unsigned long long>(c.pixels_over),
        static_cast<unsigned long long>(pixels),
        pixels ? 100.0 * static_cast<double>(c.pixels_over) / static_cast<double>(pixels) : 0.0);
    if (!psnr_ok) std::printf("FAIL: psnr below %.3f dB\n", *o.min_psnr);
    if (!ssim_ok) std::printf("FAIL: ssim below %.6f\n", *o.min_ssim);
  }
  return pass ? 0 : 1;
}

}  // namespace rowtrace
