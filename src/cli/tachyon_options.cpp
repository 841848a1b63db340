#include "cli/tachyon_options.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <map>

#include "core/error.h"

namespace rowtrace {
namespace {

// A whole number of at least `min` for Tachyon option `name`, or UsageError.
// `ours` is the rowtrace option that takes it.
long Whole(const std::vector<std::string>& args, size_t i, const std::string& name,
           const std::string& what, long min, const std::string& ours) {
  const std::string text = i < args.size() ? args[i] : "";
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || v < min || v > 1000000)
    throw UsageError(name + ": takes " + what + ", whole numbers of at least " +
                     std::to_string(min) + (text.empty() ? "" : ", not '" + text + "'") +
                     " (rowtrace: " + ours + ")");
  return v;
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Tachyon options without a rowtrace equivalent, and what to do instead.
const std::map<std::string, std::string>& Refused() {
  static const std::map<std::string, std::string> refused = {
      {"-fullshade", "the scene's SHADER_MODE sets the shading"},
      {"-mediumshade", "the scene's SHADER_MODE sets the shading"},
      {"-lowshade", "the scene's SHADER_MODE sets the shading"},
      {"-lowestshade", "the scene's SHADER_MODE sets the shading"},
      {"-shade_phong", "rowtrace shades Tachyon scenes with Tachyon's default, Blinn"},
      {"-shade_blinn", "rowtrace shades Tachyon scenes with Tachyon's default, Blinn"},
      {"-shade_blinn_fast", "rowtrace shades Tachyon scenes with Tachyon's default, Blinn"},
      {"-shade_nullphong", "rowtrace shades Tachyon scenes with Tachyon's default, Blinn"},
      {"-trans_orig", "the scene's SHADER_MODE TRANS_ORIG, TRANS_RASTER3D or TRANS_VMD"},
      {"-trans_raster3d", "the scene's SHADER_MODE TRANS_ORIG, TRANS_RASTER3D or TRANS_VMD"},
      {"-trans_vmd", "the scene's SHADER_MODE TRANS_ORIG, TRANS_RASTER3D or TRANS_VMD"},
      {"-trans_max_surfaces", "the scene's SHADER_MODE TRANS_MAX_SURFACES"},
      {"-shadow_filter_on", "the scene's SHADER_MODE SHADOW_FILTER_ON"},
      {"-shadow_filter_off", "the scene's SHADER_MODE SHADOW_FILTER_OFF"},
      {"-fog_vmd", "the scene's SHADER_MODE FOG_VMD"},
      {"-fog_normal", "the scene's FOG"},
      {"-rescale_lights", "the scene's lights"},
      {"-auto_skylight", "the scene's SHADER_MODE AMBIENT_OCCLUSION"},
      {"-add_skylight", "the scene's SHADER_MODE AMBIENT_OCCLUSION"},
      {"-skylight_samples", "the scene's AMBIENT_OCCLUSION SAMPLES"},
      {"-camfile", "a JSON animation's camera keys (docs/animation.md)"},
      {"-normalize", "nothing: rowtrace writes the image's own values"},
      {"-gamma", "nothing: rowtrace writes Tachyon's 8-bit values as Tachyon does"},
      {"-nobounding", "--intersector"},
      {"-boundthresh", "--intersector"},
      {"-spaceball", "nothing: rowtrace renders no interactive session"},
      {"-nospaceball", "nothing: rowtrace renders no interactive session"},
      {"-nocaching", "nothing"},
      {"-caching", "nothing"},
  };
  return refused;
}

}  // namespace

std::vector<std::string> TranslateTachyonOptions(const std::vector<std::string>& args) {
  std::vector<std::string> out;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    // Tachyon's options are single-dash words; rowtrace's short ones are one letter.
    if (a.size() < 3 || a[0] != '-' || a[1] == '-') {
      out.push_back(a);
      continue;
    }
    const std::string name = Lower(a);
    if (name == "-res") {
      const long w = Whole(args, i + 1, a, "WIDTH HEIGHT", 1, "--size WxH");
      const long h = Whole(args, i + 2, a, "WIDTH HEIGHT", 1, "--size WxH");
      out.push_back("--size");
      out.push_back(std::to_string(w) + "x" + std::to_string(h));
      i += 2;
    } else if (name == "-aasamples") {
      // Tachyon's N is samples beyond the first; rowtrace's grid holds at least N + 1.
      const long extra = Whole(args, i + 1, a, "N extra samples", 0, "--aa, a square");
      long side = 1;
      while (side * side < extra + 1) ++side;
      out.push_back("--aa");
      out.push_back(std::to_string(side * side));
      i += 1;
    } else if (name == "-numthreads") {
      out.push_back("--threads");
      out.push_back(std::to_string(Whole(args, i + 1, a, "N threads", 1, "--threads N")));
      i += 1;
    } else if (name == "-raydepth") {
      out.push_back("--depth");
      out.push_back(std::to_string(Whole(args, i + 1, a, "N, the ray depth", 1, "--depth N")));
      i += 1;
    } else if (name == "-format") {
      if (i + 1 >= args.size())
        throw UsageError(a +
                         ": needs an image format after it (Tachyon's option; rowtrace: "
                         "--format png|ppm|pfm|exr)");
      const std::string format = Lower(args[i + 1]);
      if (format != "png" && format != "ppm" && format != "pfm" && format != "exr")
        throw UsageError(a + " " + args[i + 1] +
                         ": rowtrace writes png, ppm, pfm or exr (--format, or -o's extension)");
      out.push_back("--format");
      out.push_back(format);
      i += 1;
    } else if (name == "-nosave") {
      out.push_back("--no-image");
    } else if (auto it = Refused().find(name); it != Refused().end()) {
      throw UsageError(
          a + " is Tachyon's option, which rowtrace does not take; instead: " + it->second);
    } else {
      out.push_back(a);
    }
  }
  return out;
}

}  // namespace rowtrace
