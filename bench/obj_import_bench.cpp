// The plain OBJ reader against the tinyobjloader path, by file size: ImportObj on a
// displaced-sphere mesh as written, and with one statement the plain reader declines
// (and tinyobjloader ignores) appended, which sends the same mesh through tinyobjloader.
// Sets which reader small files take (docs/scene-format.md).
//   build/obj_import_bench [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <cmath>
#include <string>

#include "scene/mesh_import.h"

namespace {

using namespace rowtrace;

// A sphere of about `triangles` triangles, in the format bench/displaced_sphere.cpp writes.
std::string Sphere(long triangles) {
  const long rings = std::max(3L, std::lround(std::sqrt(triangles / 4.0))), segments = 2 * rings;
  std::string text;
  char line[96];
  auto vertex = [&](double theta, double phi) {
    const double r = 1 + 0.04 * std::sin(9 * theta) * std::sin(7 * phi);
    std::snprintf(line, sizeof line, "v %.6f %.6f %.6f\n", r * std::sin(theta) * std::cos(phi),
                  r * std::cos(theta), r * std::sin(theta) * std::sin(phi));
    text += line;
  };
  vertex(0, 0);
  for (long i = 1; i < rings; ++i)
    for (long j = 0; j < segments; ++j) vertex(M_PI * i / rings, 2 * M_PI * j / segments);
  vertex(M_PI, 0);
  auto ring = [&](long i, long j) { return 2 + (i - 1) * segments + j % segments; };
  auto face = [&](long a, long b, long c) {
    std::snprintf(line, sizeof line, "f %ld %ld %ld\n", a, b, c);
    text += line;
  };
  const long south = 2 + (rings - 1) * segments;
  for (long j = 0; j < segments; ++j) face(1, ring(1, j + 1), ring(1, j));
  for (long i = 1; i + 1 < rings; ++i)
    for (long j = 0; j < segments; ++j) {
      face(ring(i, j), ring(i, j + 1), ring(i + 1, j + 1));
      face(ring(i, j), ring(i + 1, j + 1), ring(i + 1, j));
    }
  for (long j = 0; j < segments; ++j) face(south, ring(rings - 1, j), ring(rings - 1, j + 1));
  return text;
}

void Import(benchmark::State& state, bool through_tinyobj) {
  std::string text = Sphere(state.range(0));
  if (through_tinyobj) text += "bevel off\n";
  SceneFiles files({{"m.obj", text}});
  size_t triangles = 0;
  for (auto _ : state) {
    const Scene scene = ImportObj("m.obj", files);
    triangles = scene.TriangleCount();
    benchmark::DoNotOptimize(triangles);
  }
  state.counters["triangles"] = static_cast<double>(triangles);
  state.counters["MB/s"] = benchmark::Counter(
      static_cast<double>(text.size()) / 1e6 * state.iterations(), benchmark::Counter::kIsRate);
}

void BM_PlainReader(benchmark::State& state) { Import(state, false); }
void BM_TinyObjLoader(benchmark::State& state) { Import(state, true); }

BENCHMARK(BM_PlainReader)
    ->Arg(100)
    ->Arg(1000)
    ->Arg(10000)
    ->Arg(100000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TinyObjLoader)
    ->Arg(100)
    ->Arg(1000)
    ->Arg(10000)
    ->Arg(100000)
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
