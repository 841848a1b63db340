// How fast Embree alone answers the queries of a real frame, against the full render:
// the share of the render's time that is not intersection. Records every ray packet of
// one frame (primary, shadow, reflected, refracted), then replays them without shading,
// all of them and each kind alone. The replay always goes through Embree's BVH; the full
// render uses what `rowtrace render` would (the flat intersector on tiny scenes).
//   build/embree_replay_bench [--scene whitted] [--size 600x600] [--aa 4]
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>
#include <memory>
#include <string>

#include "accel/accel.h"
#include "accel/parallel.h"
#include "cli/render_command.h"
#include "cluster/frame.h"
#include "interp/interpolator.h"
#include "render/renderer.h"
#include "scene/load_scene.h"

namespace {

using namespace rowtrace;

struct Frame {
  Scene scene;
  std::unique_ptr<Accel> accel;   // what `rowtrace render` uses
  std::unique_ptr<Accel> embree;  // Embree's BVH, whatever the scene
  RenderSettings settings;
  RayLog log;
};

Frame& TheFrame() {
  static Frame frame;
  return frame;
}

void RenderFull(benchmark::State& state) {
  Frame& f = TheFrame();
  FloatModeGuard float_mode;
  const Renderer renderer(f.scene, *f.accel, f.settings);
  const Interpolator bands(renderer, InterpSettings{});
  RunOptions run;
  run.progress = false;
  uint64_t rays = 0;
  for (auto _ : state) {
    const FrameResult r = RenderFrameLocal(bands, run, 1);
    rays += r.stats.rays.Total();
    benchmark::DoNotOptimize(r.pixels.linear.pixels().data());
  }
  state.counters["rays_per_second"] =
      benchmark::Counter(static_cast<double>(rays), benchmark::Counter::kIsRate);
}

// Replays the frame's packets of the kinds asked for: closest hits, shadows or both.
void Replay(benchmark::State& state, bool closest, bool shadow) {
  Frame& f = TheFrame();
  FloatModeGuard float_mode;
  Hit hits[kPacketSize];
  RGB passed[kPacketSize];
  uint64_t rays = 0;
  for (auto _ : state) {
    for (const RayLog::Packet& p : f.log.packets) {
      const Ray* r = f.log.rays.data() + p.first;
      if (!(p.kind == RayLog::kClosest ? closest : shadow)) continue;
      rays += p.count;
      if (p.kind == RayLog::kClosest) {
        f.embree->IntersectPacket(r, p.count, hits);
        benchmark::DoNotOptimize(hits[0].t);
      } else {
        f.embree->TransmittancePacket(r, p.count, passed);
        benchmark::DoNotOptimize(passed[0].r);
      }
    }
  }
  state.counters["rays_per_second"] =
      benchmark::Counter(static_cast<double>(rays), benchmark::Counter::kIsRate);
}

}  // namespace

int main(int argc, char** argv) {
  std::string scene = "whitted", size = "600x600";
  int aa = 4;
  // Our options first; the rest goes to Google Benchmark.
  int kept = 1;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--scene") && i + 1 < argc)
      scene = argv[++i];
    else if (!std::strcmp(argv[i], "--size") && i + 1 < argc)
      size = argv[++i];
    else if (!std::strcmp(argv[i], "--aa") && i + 1 < argc)
      aa = std::atoi(argv[++i]);
    else
      argv[kept++] = argv[i];
  }
  argc = kept;
  Frame& f = TheFrame();
  SceneFiles files;
  f.scene = LoadScene(scene, files);
  f.accel = std::make_unique<Accel>(f.scene);
  // The replay goes through Embree even where the render takes the flat path.
  f.embree = std::make_unique<Accel>(f.scene, Intersector::kEmbree);
  f.settings.width = f.scene.width;
  f.settings.height = f.scene.height;
  ParseSize(size, &f.settings.width, &f.settings.height);
  f.settings.samples_per_pixel = aa;
  f.settings.max_depth = f.scene.max_depth;
  {
    Renderer recorder(f.scene, *f.accel, f.settings);
    recorder.RecordRays(&f.log);
    const Interpolator bands(recorder, InterpSettings{});
    RunOptions run;
    run.progress = false;
    RenderFrameLocal(bands, run, 1);
  }
  std::fprintf(stderr, "%s %s aa %d: %zu rays in %zu packets; the render's intersector: %s\n",
               scene.c_str(), size.c_str(), aa, f.log.rays.size(), f.log.packets.size(),
               f.accel->IntersectorName().c_str());
  benchmark::RegisterBenchmark("render_full", RenderFull)
      ->Unit(benchmark::kMillisecond)
      ->MinTime(2.0);
  benchmark::RegisterBenchmark("replay_embree", [](benchmark::State& s) { Replay(s, true, true); })
      ->Unit(benchmark::kMillisecond)
      ->MinTime(2.0);
  benchmark::RegisterBenchmark("replay_embree_closest",
                               [](benchmark::State& s) { Replay(s, true, false); })
      ->Unit(benchmark::kMillisecond)
      ->MinTime(2.0);
  benchmark::RegisterBenchmark("replay_embree_shadow",
                               [](benchmark::State& s) { Replay(s, false, true); })
      ->Unit(benchmark::kMillisecond)
      ->MinTime(2.0);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
