#include "cli/render_report.h"

#include <sys/resource.h>

#include <cstdio>
#include <nlohmann/json.hpp>

#include "cluster/cluster.h"

namespace rowtrace {
namespace {

double PeakMemoryMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) * 1024 / 1e6;
}

double SamplesPerTracedPixel(const FrameResult& frame) {
  return frame.stats.traced_pixels > 0 ? static_cast<double>(frame.stats.rays.primary) /
                                             static_cast<double>(frame.stats.traced_pixels)
                                       : 0.0;
}

}  // namespace

std::string RenderReportJson(const RenderOptions& o, const ResolvedRender& settings,
                             const FrameResult& frame, const Renderer& renderer,
                             const std::string& intersector, Isa isa, const LostObjects& lost,
                             const LoadTimes& times, const RenderTimes& t) {
  const uint64_t rays = frame.stats.rays.Total();
  const double render_s = frame.render_seconds;
  nlohmann::ordered_json j;
  j["scene"] = o.scene;
  j["width"] = settings.render.width;
  j["height"] = settings.render.height;
  if (renderer.Adaptive()) {
    j["aa_max"] = settings.render.adaptive_max;
    j["aa_min"] = settings.render.adaptive_min;
    j["aa_threshold"] = settings.render.adaptive_threshold;
  } else {
    j["aa"] = settings.render.samples_per_pixel;
  }
  j["depth"] = settings.render.max_depth;
  j["min_weight"] = settings.render.min_weight;
  j["seed"] = settings.render.seed;
  j["threads"] = frame.per_rank.empty() ? 1 : frame.per_rank[0].threads;
  j["cpus_allowed"] = AllowedCpus();  // rank 0's affinity mask
  j["seconds"] = {
      {"total", t.written - t.start},     {"load", t.loaded - t.start},     {"parse", times.parse},
      {"broadcast", times.broadcast},     {"build", times.build},           {"render", render_s},
      {"startup", frame.startup_seconds}, {"write", t.written - t.rendered}};
  j["peak_memory_mb"] = PeakMemoryMb();  // rank 0's
  j["scene_bytes"] = times.scene_bytes;  // the binary scene broadcast, under MPI
  j["pixels"] = static_cast<uint64_t>(settings.render.width) * settings.render.height;
  j["primary_samples"] = frame.stats.rays.primary;
  j["rays"] = rays;
  j["shadow_rays"] = frame.stats.rays.shadow;
  j["light_sample_rays"] = frame.stats.rays.light_sample;
  j["occlusion_rays"] = frame.stats.rays.occlusion;
  j["secondary_rays"] = frame.stats.rays.secondary;
  j["rays_per_second"] = render_s > 0 ? static_cast<double>(rays) / render_s : 0.0;
  // Mrays/s by kind, over the render's seconds (the kinds share them).
  const auto per_second = [&](uint64_t n) {
    return render_s > 0 ? static_cast<double>(n) / render_s / 1e6 : 0.0;
  };
  j["mrays_per_second"] = {{"primary", per_second(frame.stats.rays.primary)},
                           {"shadow", per_second(frame.stats.rays.shadow)},
                           {"light_sample", per_second(frame.stats.rays.light_sample)},
                           {"occlusion", per_second(frame.stats.rays.occlusion)},
                           {"secondary", per_second(frame.stats.rays.secondary)}};
  j["intersector"] = intersector;
  j["isa"] = IsaName(isa);  // every rank's: a job runs the lowest its ranks share
  j["step"] = settings.interp.step;
  j["koef"] = settings.interp.threshold;  // the paper's name, as readers of reports know it
  j["interp"] = ToString(settings.interp.mode);
  j["similar"] = ToString(settings.interp.similar);
  j["thin_guard"] = settings.interp.thin_guard;
  j["traced_pixels"] = frame.stats.traced_pixels;
  j["interpolated_pixels"] = frame.stats.interpolated_pixels;
  j["probe_rays"] = frame.stats.probe_rays;
  // Traced pixels by the samples each took ("corners": adaptive pixels that kept the mean
  // of their four corners, which they share with their neighbours).
  nlohmann::ordered_json histogram = nlohmann::ordered_json::object();
  for (int round = 0; round < Renderer::kMaxRounds; ++round)
    if (frame.stats.pixels_by_round[round] > 0) {
      const std::string key = renderer.Adaptive() && round == 0
                                  ? "corners"
                                  : std::to_string(renderer.RoundSamples(round));
      histogram[key] = histogram.value(key, uint64_t{0}) + frame.stats.pixels_by_round[round];
    }
  j["samples_histogram"] = histogram;
  j["samples_per_traced_pixel"] = SamplesPerTracedPixel(frame);
  if (o.check_lost) {
    j["objects_seen"] = lost.seen;
    j["lost_objects"] = lost.lost;
    j["lost_object_ids"] = lost.lost_ids;
    j["lost_in_bands"] = lost.lost_band_pairs;
    j["object_bands"] = lost.band_pairs;
  }
  j["resumed_rows"] = frame.resumed_rows;  // taken from the journal by --resume
  j["non_finite_samples"] = frame.stats.rays.non_finite;
  j["ranks"] = frame.ranks;
  j["schedule"] = ToString(frame.schedule);
  j["messages"] = frame.messages;
  j["bytes_sent"] = frame.bytes_sent;
  j["wire"] = ToString(settings.run.wire);
  // Per pixel that crossed the wire: rows rendered by rank 0 never do.
  uint64_t sent_rows = 0;
  for (const RankStats& r : frame.per_rank)
    if (r.rank != 0) sent_rows += static_cast<uint64_t>(r.rows);
  j["wire_bytes_per_pixel"] = sent_rows > 0
                                  ? static_cast<double>(frame.bytes_sent) /
                                        (static_cast<double>(sent_rows) * settings.render.width)
                                  : 0.0;
  nlohmann::ordered_json per_rank = nlohmann::ordered_json::array();
  for (const RankStats& r : frame.per_rank)
    per_rank.push_back({{"rank", r.rank},
                        {"host", r.host},
                        {"threads", r.threads},
                        {"rows", r.rows},
                        {"traced_pixels", r.traced_pixels},
                        {"busy_seconds", r.busy_seconds},
                        {"idle_seconds", r.idle_seconds},
                        {"finish_seconds", r.finish_seconds}});
  j["per_rank"] = per_rank;
  // A file name need not be UTF-8: its bad bytes become U+FFFD rather than an exception.
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

void WarnNonFiniteSamples(const FrameResult& frame, const ResolvedRender& settings,
                          int frame_number) {
  const RayStats& r = frame.stats.rays;
  if (r.non_finite == 0) return;
  const std::string in_frame = frame_number > 0 ? " of frame " + std::to_string(frame_number) : "";
  std::fprintf(stderr,
               "warning: %llu samples%s had non-finite radiance and were set to black, the first "
               "at pixel (%u, %llu) (reproduce with --size %dx%d and --seed %llu)\n",
               static_cast<unsigned long long>(r.non_finite), in_frame.c_str(),
               static_cast<unsigned>(r.first_non_finite & 0xffffffffu),
               static_cast<unsigned long long>(r.first_non_finite >> 32), settings.render.width,
               settings.render.height, static_cast<unsigned long long>(settings.render.seed));
}

void PrintRenderSummary(const RenderOptions& o, const ResolvedRender& settings,
                        const FrameResult& frame, const Renderer& renderer, const LostObjects& lost,
                        bool default_output, bool replaces_file) {
  const uint64_t rays = frame.stats.rays.Total();
  const double render_s = frame.render_seconds;
  char spp[64];
  if (renderer.Adaptive())
    std::snprintf(spp, sizeof spp, "%d-%d spp (mean %.2f a traced pixel)",
                  settings.render.adaptive_min, settings.render.adaptive_max,
                  SamplesPerTracedPixel(frame));
  else
    std::snprintf(spp, sizeof spp, "%d spp", settings.render.samples_per_pixel);
  std::fprintf(stderr, "rendered %s at %dx%d, %s in %.3f s (%.2f Mrays/s)\n", o.scene.c_str(),
               settings.render.width, settings.render.height, spp, render_s,
               render_s > 0 ? static_cast<double>(rays) / render_s / 1e6 : 0.0);
  if (o.check_lost)
    std::fprintf(
        stderr,
        "lost objects: %llu of %llu seen in the full trace (lost in %llu of %llu object-bands)\n",
        static_cast<unsigned long long>(lost.lost), static_cast<unsigned long long>(lost.seen),
        static_cast<unsigned long long>(lost.lost_band_pairs),
        static_cast<unsigned long long>(lost.band_pairs));
  if (!o.output.empty())
    std::fprintf(stderr, "image written to %s%s%s\n", o.output.c_str(),
                 default_output ? " (no -o given)" : "",
                 replaces_file && !default_output ? ", replacing the file that was there" : "");
}

}  // namespace rowtrace
