// Tachyon's command-line habits (`tachyon scene.dat -res 512 512 -aasamples 4 -o x.ppm`),
// put into rowtrace's options before they are parsed, or refused with the option to use.
#pragma once

#include <string>
#include <vector>

namespace rowtrace {

// Rewrites the arguments of `rowtrace render`: -res W H, -aasamples N, -numthreads N,
// -raydepth N, -format F and -nosave become --size WxH, --aa (N + 1 samples, rounded up to
// a square grid), --threads, --depth, --format and --no-image. Tachyon's other options
// (shading modes, -camfile, ...) throw UsageError naming what rowtrace has instead.
std::vector<std::string> TranslateTachyonOptions(const std::vector<std::string>& args);

}  // namespace rowtrace
