#include "cli/render_command.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <thread>

#include "accel/accel.h"
#include "accel/isa.h"
#include "accel/parallel.h"
#include "cli/number_options.h"
#include "cli/render_memory.h"
#include "cli/render_report.h"
#include "cli/render_sequence.h"
#include "cluster/cluster.h"
#include "cluster/launch.h"
#include "cluster/scene_hash.h"
#include "core/build_id.h"
#include "core/error.h"
#include "core/numbers.h"
#include "core/progress.h"
#include "image/image_io.h"
#include "interp/lost_objects.h"
#include "render/ray_tree_estimate.h"
#include "scene/load_scene.h"
#include "scene/scene_wire.h"

namespace rowtrace {

void ParseSize(const std::string& text, int* width, int* height) {
  const size_t x = text.find_first_of("xX");
  const std::string malformed =
      "--size: expected WIDTHxHEIGHT such as 800x600, not " + Quoted(text);
  auto parse = [&](const std::string& part) {
    int v = 0;
    if (!ParseInt(part, &v)) throw UsageError(malformed);
    return v;
  };
  if (x == std::string::npos) throw UsageError(malformed);
  *width = parse(text.substr(0, x));
  *height = parse(text.substr(x + 1));
  if (*width < 1 || *height < 1 || *width > 32768 || *height > 32768)
    throw UsageError("--size: each side must be from 1 to 32768 pixels, not " + Quoted(text));
}

namespace {
constexpr int kMaxSamplesPerPixel = 1024;
constexpr int kMaxDepth = 64;
constexpr uint64_t kMaxSeed = 4294967295;  // 32 bits, as POV-Ray's and most renderers' seeds
constexpr int kMaxThreads = 4096;
constexpr int kMaxStep = 16;
// Adaptive sampling defaults, chosen by bench/quality.sh (docs/interpolation.md).
constexpr int kDefaultAaMin = 2;
constexpr double kDefaultAaThreshold = 7.0;
constexpr double kDefaultMinWeight = 1.0 / 255;

std::string FormatDefault(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}
}  // namespace

void AddRenderOptions(CLI::App& app, RenderOptions& o) {
  app.add_option("scene", o.scene,
                 "A built-in or shipped scene's name (`rowtrace scenes` lists them) or a .json, "
                 ".nff, .obj or Tachyon .dat file")
      ->capture_default_str();
  CLI::Option* output =
      AddFileOption(app, "-o,--output", o.output,
                    "Image file to write: .png, .ppm, .pfm or .exr (default: SCENE.png here)");
  app.add_flag("--no-image", o.no_image,
               "Write no image: render for --report, --profile or --traced-map only")
      ->excludes(output);
  app.add_option("--format", o.format,
                 "Image format: png|ppm|pfm|exr; the default output's, and it must agree with "
                 "-o's extension (Tachyon's -format)");
  app.add_option("--size", o.size, "Image size WIDTHxHEIGHT (default: the scene's own)");
  CLI::Option* aa = AddWholeOption(
      app, "--aa", o.aa, 1, kMaxSamplesPerPixel,
      "Samples per pixel, a perfect square (1, 4, 9, 16, ...) (default: the scene's own, a "
      "Tachyon scene's ANTIALIASING, else 1)");
  AddWholeOption(
      app, "--aa-max", o.aa_max, 4, kMaxSamplesPerPixel,
      "Adaptive sampling: at most this many samples a pixel, a perfect square (4, 9, 16, ...)")
      ->excludes(aa);
  AddWholeOption(app, "--aa-min", o.aa_min, 2, kMaxSamplesPerPixel,
                 "Adaptive sampling: samples every pixel takes first (default " +
                     std::to_string(kDefaultAaMin) + ")");
  AddRealOption(app, "--aa-threshold", o.aa_threshold, 0, 255, true,
                "Adaptive sampling: a pixel stops when the standard error of its mean is at most "
                "this, in 8-bit "
                "display units (default " +
                    FormatDefault(kDefaultAaThreshold) + ")");
  AddWholeOption(app, "--depth", o.depth, 1, kMaxDepth,
                 "Maximum ray depth; the primary ray is 1 (default: the scene's, usually 5)");
  AddRealOption(app, "--min-weight", o.min_weight, 0, 1, false,
                "Cast no reflected or refracted ray whose weight (product of the factors along its "
                "path) is below "
                "this; 0 follows every ray to --depth (default 1/255, POV-Ray's adc_bailout)");
  AddWholeOption(app, "--ao", o.ao, 0, AmbientOcclusion::kMaxSamples,
                 "Ambient occlusion: rays each shaded point sends over its hemisphere, on any "
                 "scene (0: off; default: the scene's own)");
  AddRealOption(app, "--ao-distance", o.ao_distance, 0, 1e30, true,
                "Ambient occlusion: how far its rays look for what blocks the sky (default: the "
                "scene's, else unlimited)");
  AddWholeOption(app, "--seed", o.seed, 0, kMaxSeed, "Seed of the sample jitter");
  AddWholeOption(app, "--threads", o.threads, 1, kMaxThreads,
                 "Threads per process (default: cores per rank on the host)");
  AddFileOption(app, "--report", o.report, "Write a JSON report of the run to this file");
  app.add_flag("-q,--quiet", o.quiet, "No progress display and no summary on stderr");
  app.add_flag("--strict", o.strict,
               "Refuse a scene file with a problem other readers recover from (a missing MTL "
               "file or texture, an unknown material, a zero normal) instead of warning");
  AddWholeOption(app, "--step", o.step, 1, kMaxStep,
                 "Interpolation step: trace every K-th pixel (1 traces all)");
  AddWholeOption(app, "--threshold", o.threshold, 0, 255,
                 "Largest per-channel difference (8-bit units) that allows interpolation");
  AddWholeOption(app, "--koef", o.threshold, 0, 255, "The paper's name for --threshold");
  app.add_option("--interp", o.interp,
                 "Interpolation along rows (row: a failed segment is traced whole, as the "
                 "paper's; bisect: traced at its middle, its halves tested again) or over KxK "
                 "blocks: row|bisect|block")
      ->capture_default_str();
  app.add_option("--similar", o.similar,
                 "Similarity test: color (the paper's), object (colour and surfaces) or surface "
                 "(surfaces alone, for noisy images: occlusion, area lights, a lens)")
      ->capture_default_str();
  app.add_option(
         "--thin-guard", o.thin_guard,
         "Guard against losing thin objects: on|off|auto (auto: on with object and surface)")
      ->capture_default_str();
  app.add_option(
         "--intersector", o.intersector,
         "Ray queries: auto (tiny scenes test every primitive, others use Embree's BVH) or embree")
      ->capture_default_str();
  AddFileOption(app, "--traced-map", o.traced_map,
                "PNG showing traced (white), interpolated (black), retraced (red) pixels; under "
                "--aa-max a traced "
                "pixel's brightness is its samples over the maximum");
  app.add_flag("--check-lost", o.check_lost,
               "Also trace every pixel and count objects the interpolation lost");
  app.add_option("--schedule", o.schedule, "Work split across MPI ranks: paper|interleaved|dynamic")
      ->capture_default_str();
  AddFileOption(app, "--checkpoint", o.checkpoint,
                "Journal finished rows to this file as they arrive");
  app.add_flag("--resume", o.resume, "Continue the render journalled in --checkpoint");
  AddFileOption(app, "--profile", o.profile,
                "Write each band's render time and wire bytes to this CSV file");
  app.add_option("--frames", o.frames,
                 "Frames of an animated scene to render: all, K, or A-B (default all); numbered "
                 "from 1");
  app.add_flag("--overwrite", o.overwrite,
               "Replace existing frames (or video) of an animation; without it they are refused");
  app.add_option("--wire", o.wire,
                 "How ranks send finished bands: auto (the output file's own form), png (its PNG "
                 "segments), "
                 "rgb8 (8-bit rows, zstd), float (exact floats, zstd) or raw (12 bytes a pixel)")
      ->capture_default_str();
}

namespace {

// The form the root keeps bands in follows the output file (none without one; linear
// rows too under a journal); auto sends each band in the form the root keeps, so the
// root converts nothing.
void ResolveWire(const RenderOptions& o, RunOptions* run) {
  // A video is made from the frames' 8-bit rows, as a PPM file is.
  const std::string image_path = IsVideoPath(o.output) ? "frame.ppm" : o.output;
  const BandForm file_form =
      o.output.empty() ? kBandMissing : NativeForm(FormatFromPath(image_path));
  run->keep_form = file_form;
  const bool journal = !o.checkpoint.empty();
  if (o.wire == "auto") {
    if (journal || file_form == kBandLinear)
      run->wire = Wire::kFloat;
    else if (file_form == kBandPng)
      run->wire = Wire::kPng;
    else
      run->wire = Wire::kRgb8;  // an 8-bit file, or none: the cheapest exact form
    return;
  }
  run->wire = ParseOptionText("--wire", [&] { return ParseWire(o.wire); });
  const BandForm delivered = DeliveredForm(run->wire);
  if (journal && delivered != kBandLinear)
    throw UsageError("--wire " + o.wire +
                     ": --checkpoint journals float rows; use --wire float, raw or auto");
  if (file_form == kBandLinear && delivered != kBandLinear)
    throw UsageError("--wire " + o.wire + ": " + o.output +
                     " stores floats; use --wire float, raw or auto");
  if (file_form == kBandDisplay && delivered == kBandPng)
    throw UsageError("--wire png: " + o.output +
                     " is not a PNG file; use --wire rgb8, float, raw or auto");
}

void ResolveAdaptive(const RenderOptions& o, RenderSettings* render) {
  if (!o.aa_max) {
    if (o.aa_min)
      throw UsageError("--aa-min: only with --aa-max, which switches adaptive sampling on");
    if (o.aa_threshold)
      throw UsageError("--aa-threshold: only with --aa-max, which switches adaptive sampling on");
    return;
  }
  const int max = *o.aa_max;
  if (SampleGridSide(max) == 0)
    throw UsageError("--aa-max: must be a perfect square (4, 9, 16, ...), not " +
                     std::to_string(max));
  if (o.aa_min && *o.aa_min > max)
    throw UsageError("--aa-min: " + std::to_string(*o.aa_min) + " is more than --aa-max " +
                     std::to_string(max));
  render->adaptive_max = max;
  render->adaptive_min = o.aa_min.value_or(std::min(kDefaultAaMin, max));
  render->adaptive_threshold = static_cast<float>(o.aa_threshold.value_or(kDefaultAaThreshold));
}

// Checks every option against the others and the scene before any work starts.
ResolvedRender Resolve(const RenderOptions& o, const Scene& scene) {
  ResolvedRender r;
  r.render.width = scene.width;
  r.render.height = scene.height;
  if (!o.size.empty()) ParseSize(o.size, &r.render.width, &r.render.height);
  if (o.aa && SampleGridSide(*o.aa) == 0)
    throw UsageError("--aa: samples per pixel must be a perfect square (1, 4, 9, 16, ...), not " +
                     std::to_string(*o.aa));
  // A scene's own count (Tachyon's ANTIALIASING n asks for n + 1 samples) is taken as the
  // nearest grid that holds as many: 13 samples are 16, 4 x 4.
  int scene_grid = 1;
  while (scene_grid * scene_grid < scene.samples) ++scene_grid;
  r.render.samples_per_pixel = o.aa.value_or(scene_grid * scene_grid);
  ResolveAdaptive(o, &r.render);
  r.render.max_depth = o.depth.value_or(scene.max_depth);
  r.render.min_weight = static_cast<float>(o.min_weight.value_or(kDefaultMinWeight));
  r.render.occlusion_samples = o.ao.value_or(-1);
  r.render.occlusion_distance = static_cast<float>(o.ao_distance.value_or(0));
  if (o.ao_distance && OcclusionOf(scene, r.render).samples == 0)
    throw UsageError("--ao-distance: the scene has no ambient occlusion; give --ao too");
  r.render.seed = o.seed;
  r.interp.step = o.step;
  r.interp.threshold = o.threshold;
  if (o.interp == "row")
    r.interp.mode = InterpMode::kRow;
  else if (o.interp == "bisect")
    r.interp.mode = InterpMode::kBisect;
  else if (o.interp == "block")
    r.interp.mode = InterpMode::kBlock;
  else
    throw UsageError("--interp: expected row, bisect or block, not '" + o.interp + "'");
  if (o.similar == "color" || o.similar == "colour")
    r.interp.similar = Similarity::kColor;
  else if (o.similar == "object")
    r.interp.similar = Similarity::kObject;
  else if (o.similar == "surface")
    r.interp.similar = Similarity::kSurface;
  else
    throw UsageError("--similar: expected color, object or surface, not " + Quoted(o.similar));
  // Without the colours, a checker's edge is seen only in the signatures.
  r.render.checker_cells_in_signatures = r.interp.similar == Similarity::kSurface;
  if (o.thin_guard == "auto")
    r.interp.thin_guard = r.interp.similar != Similarity::kColor;
  else if (o.thin_guard == "on")
    r.interp.thin_guard = true;
  else if (o.thin_guard == "off")
    r.interp.thin_guard = false;
  else
    throw UsageError("--thin-guard: expected on, off or auto, not '" + o.thin_guard + "'");

  if (o.intersector == "auto")
    r.intersector = Intersector::kAuto;
  else if (o.intersector == "embree")
    r.intersector = Intersector::kEmbree;
  else
    throw UsageError("--intersector: expected auto or embree, not '" + o.intersector + "'");

  ResolveWire(o, &r.run);
  r.run.schedule = ParseOptionText("--schedule", [&] { return ParseSchedule(o.schedule); });
  if (o.resume && o.checkpoint.empty())
    throw UsageError("--resume needs --checkpoint FILE naming the journal");
  r.run.checkpoint = o.checkpoint;
  r.run.resume = o.resume;
  // 0: RenderFrame's own choice. More than the pool can run would get no more threads,
  // only lanes that wait their turn; RunRender says so.
  r.run.threads = std::min(o.threads.value_or(0), PoolThreadCeiling());
  r.run.progress = !o.quiet;
  r.run.keep_origins = !o.traced_map.empty() || o.check_lost;  // --check-lost reads the map
  r.run.profile_bands = !o.profile.empty();
  return r;
}

// Under adaptive sampling a traced pixel's brightness is its samples over the most it may take.
Image OriginMap(const std::vector<PixelOrigin>& origins, int width, int height,
                const Renderer& renderer) {
  Image map(width, height);
  const float most = static_cast<float>(renderer.RoundSamples(Renderer::kMaxRounds - 1));
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const PixelOrigin o = origins[static_cast<size_t>(y) * width + x];
      const float v = static_cast<float>(renderer.RoundSamples(OriginRound(o))) / most;
      switch (OriginKind(o)) {
        case PixelOrigin::kTraced:
          map.at(x, y) = RGB(v);
          break;
        case PixelOrigin::kInterpolated:
          map.at(x, y) = RGB(0);
          break;
        case PixelOrigin::kTracedAfterTest:
          map.at(x, y) = RGB(v, 0, 0);
          break;
      }
    }
  return map;
}

// The scene, its settings and hash on one rank, and the bytes rank 0 sends the others.
struct LoadedScene {
  std::optional<Scene> scene;
  Animation animation;
  std::string animation_bytes;
  std::optional<ResolvedRender> settings;
  uint64_t hash = 0;
  std::string bytes;
  LoadTimes times;
};

// Rank 0's part: the scene from its files (whose text is let go once parsed), checked
// against the options, hashed, and encoded for the other ranks when there are any.
void LoadFromFiles(const RenderOptions& o, bool distributed, LoadedScene* out) {
  double t = WallSeconds();
  {
    SceneFiles files;
    files.set_strict(o.strict);
    AnimatedScene loaded = LoadAnimatedScene(o.scene, files);
    CheckOutputsSpareInputs(SingleOutputFiles(o), files);
    out->scene.emplace(std::move(loaded.base));
    out->animation = std::move(loaded.animation);
  }
  out->settings.emplace(Resolve(o, *out->scene));
  out->hash = HashScene(*out->scene);
  out->times.parse = WallSeconds() - t;
  if (distributed) {
    t = WallSeconds();
    out->bytes = EncodeScene(*out->scene, out->hash);
    out->times.scene_bytes = out->bytes.size();
    out->animation_bytes = EncodeAnimation(out->animation);
    out->times.broadcast = WallSeconds() - t;
  }
}

// Root: an animated scene's frames, checked against the options and the files there;
// for a still scene, a refusal of what only an animation takes.
void PlanFrames(const RenderOptions& o, bool default_output, const LoadedScene& load,
                SequenceJob* job, std::vector<int>* todo) {
  if (!load.animation.animated()) {
    if (!o.frames.empty() && o.frames != "1" && o.frames != "all")
      throw UsageError("--frames " + o.frames + ": " + o.scene +
                       " is not animated (it has one frame)");
    if (IsVideoPath(o.output) || NamesFrames(o.output))
      throw UsageError("-o " + o.output + ": " + o.scene +
                       " is not animated; give a plain image file name");
    return;
  }
  if (!o.traced_map.empty()) throw UsageError("--traced-map: not with an animated scene");
  if (o.check_lost) throw UsageError("--check-lost: not with an animated scene");
  job->plan = PlanSequence(o, load.animation, default_output);
  job->base = &*load.scene;
  job->animation = &load.animation;
  job->settings = *load.settings;
  *todo = FramesToRender(o, *job);
}

// Every rank, once the scene is shared: a rank whose decoding failed takes the still
// scene's path, whose agreement this one's meets.
int RenderAnimation(const RenderOptions& o, Cluster& cluster, const LoadedScene& load, int failed,
                    std::string why, double t_start, SequenceJob* job, std::vector<int> todo) {
  if (!failed) {
    try {
      CheckBuffersFit(
          RenderBuffers(o, *load.settings, cluster.is_root(), cluster.distributed(), kLiveFrames));
    } catch (const Error& e) {
      failed = e.exit_code();
      why = e.what();
    }
  }
  cluster.WaitQuietly();
  if (const int code = cluster.Agree(failed, why)) return code;
  job->base = &*load.scene;
  job->animation = &load.animation;
  job->settings = *load.settings;
  job->times = load.times;
  job->t_start = t_start;
  return RunSequence(o, cluster, *job, std::move(todo));
}

// The BVH build takes every CPU this rank may run on, whatever --threads says for
// rendering; ranks bound to the same CPUs build at the same time, so each takes its share.
void BuildAccel(const Cluster& cluster, LoadProgress* progress, LoadedScene* load,
                std::optional<Accel>* out) {
  const int cpus = AllowedCpus();
  const int threads = cpus > 0 ? std::max(1, cpus / std::max(1, cluster.ranks_sharing_cpus())) : 0;
  const double t = WallSeconds();
  const size_t triangles = load->scene->TriangleCount();
  if (progress && triangles > 0)
    progress->Stage("building the BVH of " + std::to_string(triangles) + " triangles");
  out->emplace(*load->scene, load->settings->intersector, threads);
  load->times.build = WallSeconds() - t;
}

// A deep --depth whose ray trees keep branching (a small --min-weight cuts none) can take
// days: said before the render starts, with the estimate, when it would pass 10 minutes.
void WarnOfDeepRayTrees(const Scene& scene, const Accel& accel, const RenderSettings& render,
                        const Cluster& cluster) {
  if (render.max_depth <= kProbeDepth) return;
  const int cpus = std::max(1, AllowedCpus());
  const double threads = static_cast<double>(cluster.size()) *
                         std::max(1, cpus / std::max(1, cluster.ranks_sharing_cpus()));
  const double samples = static_cast<double>(render.width) * render.height *
                         (render.adaptive_max > 0 ? render.adaptive_min : render.samples_per_pixel);
  // The cold pace first, in a millisecond: only a render it puts past the bound is worth
  // the warm passes' tens of milliseconds.
  RayTreeEstimate e = EstimateRayTree(scene, accel, render, false);
  if (!(e.rays_per_sample * samples * e.seconds_per_ray / threads > 600)) return;
  e = EstimateRayTree(scene, accel, render, true);
  const double seconds = e.rays_per_sample * samples * e.seconds_per_ray / threads;
  if (!(seconds > 600)) return;
  const double hours = seconds / 3600;
  const auto [amount, unit] = hours >= 48  ? std::pair(hours / 24, "days")
                              : hours >= 1 ? std::pair(hours, "hours")
                                           : std::pair(seconds / 60, "minutes");
  std::fprintf(stderr,
               "warning: --depth %d: the rays here multiply %.2fx a level at depth %d and "
               "--min-weight %g cuts too few; about %.2g rays, some %.2g %s on %g threads. A "
               "lower --depth or a larger --min-weight (default 1/255) shortens it\n",
               render.max_depth, e.growth, e.probe_depth, static_cast<double>(render.min_weight),
               e.rays_per_sample * samples, amount, unit, threads);
}

}  // namespace

// What every pixel depends on, one line, for the journal and for ranks to compare.
namespace {

// Checks every file the render will write before any work; returns whether the image
// replaces a file that is there.
bool CheckOutputs(const RenderOptions& o) {
  bool replaces_file = false;
  // A sequence's outputs are checked once the scene says how many frames it has.
  if (!o.output.empty() && !IsVideoPath(o.output) && !NamesFrames(o.output)) {
    FormatFromPath(o.output);
    CheckOutputPath(o.output);
    replaces_file = std::filesystem::exists(o.output);
  }
  if (!o.traced_map.empty()) {
    if (FormatFromPath(o.traced_map) != ImageFormat::kPng)
      throw UsageError("--traced-map: must be a .png file");
    CheckOutputPath(o.traced_map);
  }
  if (!o.report.empty()) CheckOutputPath(o.report);
  if (!o.profile.empty()) CheckOutputPath(o.profile);
  CheckDistinctFiles(SingleOutputFiles(o));
  return replaces_file;
}

}  // namespace

std::string ProfileCsv(const Interpolator& bands, const FrameResult& frame, Wire wire) {
  std::string csv = "# width=" + std::to_string(bands.width()) + " wire=" + ToString(wire) +
                    "\nband,first_row,rows,seconds,bytes\n";
  for (int b = 0; b < bands.BandCount(); ++b)
    csv += std::to_string(b) + "," + std::to_string(bands.FirstRow(b)) + "," +
           std::to_string(bands.RowsIn(b)) + "," + std::to_string(frame.band_seconds[b]) + "," +
           std::to_string(frame.band_bytes[b]) + "\n";
  return csv;
}

std::string SettingsLine(const ResolvedRender& r, uint64_t scene_hash) {
  char line[512];
  std::snprintf(line, sizeof line,
                "scene=%016llx size=%dx%d aa=%d depth=%d seed=%llu step=%d koef=%d interp=%s "
                "similar=%s thin_guard=%s intersector=%s",
                static_cast<unsigned long long>(scene_hash), r.render.width, r.render.height,
                r.render.samples_per_pixel, r.render.max_depth,
                static_cast<unsigned long long>(r.render.seed), r.interp.step, r.interp.threshold,
                ToString(r.interp.mode).c_str(), ToString(r.interp.similar).c_str(),
                r.interp.thin_guard ? "on" : "off",
                r.intersector == Intersector::kEmbree ? "embree" : "auto");
  std::string text = line;
  std::snprintf(line, sizeof line, " min_weight=%.9g", static_cast<double>(r.render.min_weight));
  text += line;
  text += " build=" + BuildId();
  if (r.render.occlusion_samples >= 0 || r.render.occlusion_distance > 0) {
    std::snprintf(line, sizeof line, " ao=%d ao_distance=%.9g", r.render.occlusion_samples,
                  static_cast<double>(r.render.occlusion_distance));
    text += line;
  }
  if (r.render.adaptive_max > 0) {
    std::snprintf(line, sizeof line, " aa_max=%d aa_min=%d aa_threshold=%.9g",
                  r.render.adaptive_max, r.render.adaptive_min,
                  static_cast<double>(r.render.adaptive_threshold));
    text += line;
  }
  return text;
}

std::string DefaultOutputName(const std::string& scene, const std::string& format) {
  std::string name = scene.substr(scene.find_last_of('/') + 1);
  const size_t dot = name.find_last_of('.');
  if (dot != std::string::npos && dot > 0) name.resize(dot);
  for (char& c : name)
    if (c == ':') c = '-';
  return (name.empty() ? std::string("image") : name) + "." + (format.empty() ? "png" : format);
}

int RunRender(const RenderOptions& options) {
  const double t_start = WallSeconds();
  Cluster cluster;  // joins the MPI job when an MPI launcher started this process
  if (!cluster.launch_problem().empty()) {
    // Every copy finds the same problem; the first says it, and none renders or writes.
    if (LaunchRank() == 0) std::fprintf(stderr, "error: %s\n", cluster.launch_problem().c_str());
    return 2;
  }
  RenderOptions o = options;
  const bool default_output = o.output.empty() && !o.no_image;
  if (!o.format.empty()) {
    if (o.format != "png" && o.format != "ppm" && o.format != "pfm" && o.format != "exr") {
      if (LaunchRank() == 0)
        std::fprintf(stderr, "error: --format %s: rowtrace writes png, ppm, pfm or exr\n",
                     o.format.c_str());
      return 2;
    }
    const size_t dot = o.output.find_last_of('.');
    std::string ext = dot == std::string::npos ? "" : o.output.substr(dot + 1);
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (!o.output.empty() && ext != o.format) {
      if (LaunchRank() == 0)
        std::fprintf(stderr,
                     "error: --format %s disagrees with -o %s: the extension names the "
                     "format\n",
                     o.format.c_str(), o.output.c_str());
      return 2;
    }
  }
  if (default_output) o.output = DefaultOutputName(o.scene, o.format);
  bool replaces_file = false;
  int failed = 0;
  std::string why;
  auto attempt = [&](auto step) {
    try {
      step();
    } catch (const Error& e) {
      failed = e.exit_code();
      why = e.what();
    }
  };
  // Rank 0 checks what it alone can (output paths, the scene's files on its disk) and
  // loads the scene; the other ranks receive it loaded, as bytes, and build their own BVH.
  LoadedScene load;
  std::optional<LoadProgress> load_progress;
  if (cluster.is_root()) load_progress.emplace(!o.quiet);
  SequenceJob job;
  std::vector<int> todo;
  if (cluster.is_root())
    attempt([&] {
      replaces_file = CheckOutputs(o);  // first, so that a bad path costs no render
      LoadFromFiles(o, cluster.distributed(), &load);
      PlanFrames(o, default_output, load, &job, &todo);
    });
  cluster.WaitQuietly();
  if (const int code = cluster.Agree(failed, why)) return code;
  if (cluster.is_root() && o.threads && *o.threads > PoolThreadCeiling())
    std::fprintf(stderr,
                 "warning: --threads %d: this host runs at most %d threads a process; using %d\n",
                 *o.threads, PoolThreadCeiling(), PoolThreadCeiling());
  if (cluster.distributed()) {
    const double t = WallSeconds();
    const int others = cluster.size() - 1;
    if (load_progress)
      load_progress->Stage("sending the scene to " + std::to_string(others) +
                           (others == 1 ? " rank" : " ranks"));
    cluster.ShareBytes(&load.bytes);
    cluster.ShareBytes(&load.animation_bytes);
    if (!cluster.is_root())
      attempt([&] {
        load.scene.emplace(DecodeCheckedScene(load.bytes, &load.hash));
        load.animation = DecodeAnimation(load.animation_bytes);
        load.settings.emplace(Resolve(o, *load.scene));
      });
    load.bytes = std::string();
    load.animation_bytes = std::string();
    load.times.broadcast += WallSeconds() - t;
  }
  // Ranks on CPUs of different generations all run the lowest ISA they share: Embree's
  // hits differ between ISAs, and the image must not depend on which rank traced a row.
  UseIsa(static_cast<Isa>(cluster.Lowest(static_cast<int>(ActiveIsa()))));
  if (load.animation.animated()) {
    load_progress.reset();
    return RenderAnimation(o, cluster, load, failed, why, t_start, &job, std::move(todo));
  }
  // Rank 0 builds its BVH while the others decode and check the scene; they agree after.
  std::optional<Accel> built;
  if (!failed) {
    load.settings->run.scene_hash = load.hash;
    load.settings->run.settings = SettingsLine(*load.settings, load.hash);
    attempt([&] {
      CheckBuffersFit(
          RenderBuffers(o, *load.settings, cluster.is_root(), cluster.distributed(), 1));
    });
  }
  if (!failed) BuildAccel(cluster, load_progress ? &*load_progress : nullptr, &load, &built);
  cluster.WaitQuietly();  // a rank done first sleeps, leaving the CPUs to those still building
  if (const int code = cluster.Agree(failed, why)) return code;
  const Scene& scene = *load.scene;
  ResolvedRender& settings = *load.settings;
  const Accel& accel = *built;
  LoadTimes& times = load.times;
  load_progress.reset();
  const double t_loaded = WallSeconds();

  FloatModeGuard float_mode;
  if (cluster.is_root()) WarnOfDeepRayTrees(scene, accel, settings.render, cluster);
  const Renderer renderer(scene, accel, settings.render);
  const Interpolator bands(renderer, settings.interp);
  const FrameResult frame = RenderFrame(bands, settings.run, cluster);
  if (!frame.is_root) return frame.exit_code;
  const double t_rendered = WallSeconds();
  WarnNonFiniteSamples(frame, settings, 0);
  LostObjects lost;
  if (o.check_lost)
    lost = CountLostObjects(bands.source(), bands.width(), bands.height(), bands.BandHeight(),
                            frame.origins);

  if (!o.output.empty()) {
    // Said even under --quiet: nobody asked for this file to be replaced by name.
    if (default_output && replaces_file)
      std::fprintf(stderr, "no -o given: replacing %s with the image of %s\n", o.output.c_str(),
                   o.scene.c_str());
    WriteImage(o.output, frame.pixels);
  }
  if (!o.traced_map.empty())
    WriteImage(o.traced_map,
               OriginMap(frame.origins, frame.pixels.width, frame.pixels.height, renderer));
  if (!o.profile.empty())
    WriteFileAtomically(o.profile, ProfileCsv(bands, frame, settings.run.wire));
  const double t_written = WallSeconds();

  const RenderTimes times_of_run{t_start, t_loaded, t_rendered, t_written};
  if (!o.report.empty())
    WriteFileAtomically(o.report,
                        RenderReportJson(o, settings, frame, renderer, accel.IntersectorName(),
                                         accel.isa(), lost, times, times_of_run));
  if (!o.quiet)
    PrintRenderSummary(o, settings, frame, renderer, lost, default_output, replaces_file);
  cluster.EndIfFrozen(o.output.empty() ? std::string("the render's outputs are")
                                       : "the image " + o.output + " is");
  return 0;
}

}  // namespace rowtrace
