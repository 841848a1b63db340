// `rowtrace render`: options, and the run from scene to image file and report.
#pragma once

#include <string>

#include "cluster/frame.h"
#include "interp/band_renderer.h"
#include "render/renderer.h"

namespace CLI {
class App;
}

namespace rowtrace {

struct RenderOptions {
  std::string scene = "whitted";
  std::string output;      // image file; empty renders without writing
  std::string size;        // "WxH"; empty keeps the scene's own
  int aa = 1;
  int depth = -1;          // -1 keeps the scene's own
  uint64_t seed = 0;
  int threads = 0;
  std::string report;      // JSON report file
  bool quiet = false;
  // Interpolation.
  int step = 1;
  int koef = 3;
  std::string interp = "row";
  std::string similar = "object";
  std::string thin_guard = "auto";  // auto: on with --similar object
  std::string traced_map;           // PNG of which pixels were traced
  bool check_lost = false;
  // Distribution.
  std::string schedule = "dynamic";
  std::string checkpoint;
  bool resume = false;
  std::string profile;  // CSV of per-band render times
  std::string intersector = "auto";
};

void AddRenderOptions(CLI::App& app, RenderOptions& options);
int RunRender(const RenderOptions& options);

// Parses "WxH"; throws UsageError naming the option on anything else or a side outside
// 1..32768.
void ParseSize(const std::string& text, int* width, int* height);

}  // namespace rowtrace
