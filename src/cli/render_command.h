// `rowtrace render`: options, and the run from scene to image file and report.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "cluster/frame.h"
#include "interp/interpolator.h"
#include "render/renderer.h"

namespace CLI {
class App;
}

namespace rowtrace {

struct RenderOptions {
  std::string scene = "whitted";
  std::string output;         // image file; empty writes DefaultOutputName(scene) here
  bool no_image = false;      // render for the report, timings or maps only
  std::string format;         // png|ppm|pfm|exr: the default output's; must agree with -o's
  std::string size;           // "WxH"; empty keeps the scene's own
  std::optional<int> aa;      // unset: the scene's own (Tachyon's ANTIALIASING), else 1
  std::optional<int> aa_max;  // adaptive sampling, when set
  std::optional<int> aa_min;
  std::optional<double> aa_threshold;
  std::optional<int> depth;          // unset keeps the scene's own
  std::optional<double> min_weight;  // unset: kDefaultMinWeight
  std::optional<int> ao;             // ambient occlusion's samples; unset keeps the scene's
  std::optional<double> ao_distance;
  uint64_t seed = 0;
  std::optional<int> threads;  // unset: cores per rank on the host
  std::string report;          // JSON report file
  bool quiet = false;
  bool strict = false;  // what a loader could recover from in the scene's files is an error
  // Interpolation.
  int step = 1;
  int threshold = 3;  // --threshold, or the paper's --koef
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
  std::string wire = "auto";  // how workers send bands: auto|png|rgb8|float|raw
  // Animation.
  std::string frames;      // --frames A-B|all|K; empty: all of an animated scene's frames
  bool overwrite = false;  // replace existing frames or video
};

void AddRenderOptions(CLI::App& app, RenderOptions& options);
// Where an image goes when no -o is given, as POV-Ray and Tachyon have a default: the
// scene's name (a file's base name, a built-in's name with ':' as '-') plus .png, in the
// current folder. `format` (png when empty) is its extension.
std::string DefaultOutputName(const std::string& scene, const std::string& format = "");
int RunRender(const RenderOptions& options);

// The options resolved against each other and the scene.
struct ResolvedRender {
  RenderSettings render;
  InterpSettings interp;
  RunOptions run;
  Intersector intersector = Intersector::kAuto;
};

// Seconds of the load's parts on this rank: parsing the files (rank 0), encoding, sending
// and decoding the loaded scene (under MPI), building the BVH.
struct LoadTimes {
  double parse = 0, broadcast = 0, build = 0;
  uint64_t scene_bytes = 0;  // the encoded scene rank 0 sends (0 in one process)
};

// --profile's CSV: each band's rows, render seconds and wire bytes.
std::string ProfileCsv(const Interpolator& bands, const FrameResult& frame, Wire wire);

// What every pixel depends on, one line, for the journal and for ranks to compare.
std::string SettingsLine(const ResolvedRender& r, uint64_t scene_hash);

// Parses "WxH"; throws UsageError naming the option on anything else or a side outside
// 1..32768.
void ParseSize(const std::string& text, int* width, int* height);

}  // namespace rowtrace
