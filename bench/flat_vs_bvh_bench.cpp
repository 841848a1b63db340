// Where the flat intersector stops paying: closest-hit and shadow packets against scenes of
// N spheres or N triangles, through FlatIntersector and through Embree's BVH. FlatIntersector's
// kMaxPrimitives is set from this.
//   build/flat_vs_bvh_bench [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "accel/accel.h"

namespace {

using namespace rowtrace;

Scene RandomScene(int n, bool triangles) {
  Scene s;
  s.AddMaterial(Material{});
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> pos(-5, 5), size(0.2f, 1.0f);
  TriangleMesh mesh;
  for (int i = 0; i < n; ++i) {
    const Vec3f c(pos(rng), pos(rng), pos(rng) + 10);
    if (!triangles) {
      s.spheres.push_back(Sphere{c, size(rng), 0, false});
      continue;
    }
    const float r = size(rng);
    const auto base = static_cast<uint32_t>(mesh.positions.size());
    mesh.positions.insert(mesh.positions.end(),
                          {c + Vec3f(-r, -r, 0), c + Vec3f(r, -r, 0), c + Vec3f(0, r, r)});
    mesh.indices.insert(mesh.indices.end(), {base, base + 1, base + 2});
  }
  if (triangles) s.meshes.push_back(mesh);
  return s;
}

// Camera-like rays from the origin towards the scene, in packets of neighbours.
std::vector<Ray> Rays() {
  std::vector<Ray> rays;
  for (int y = 0; y < 128; ++y)
    for (int x = 0; x < 128; ++x)
      rays.push_back(
          Ray{{0, 0, 0}, Normalize(Vec3f((x - 64) / 96.0f, (y - 64) / 96.0f, 1)), 0, 30});
  return rays;
}

void Run(benchmark::State& state, Intersector which, bool triangles, bool shadow) {
  const Scene scene = RandomScene(static_cast<int>(state.range(0)), triangles);
  const Accel accel(scene, which);
  const std::vector<Ray> rays = Rays();
  Hit hits[kPacketSize];
  RGB passed[kPacketSize];
  for (auto _ : state) {
    for (size_t i = 0; i < rays.size(); i += kPacketSize) {
      if (shadow) {
        accel.TransmittancePacket(&rays[i], kPacketSize, passed);
        benchmark::DoNotOptimize(passed[0].r);
      } else {
        accel.IntersectPacket(&rays[i], kPacketSize, hits);
        benchmark::DoNotOptimize(hits[0].t);
      }
    }
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * rays.size()));
}

void Register(const char* name, Intersector which, bool triangles, bool shadow) {
  benchmark::RegisterBenchmark(name,
                               [=](benchmark::State& st) { Run(st, which, triangles, shadow); })
      ->RangeMultiplier(2)
      ->Range(4, 64)
      ->Unit(benchmark::kMicrosecond);
}

}  // namespace

int main(int argc, char** argv) {
  Register("spheres/closest/flat", Intersector::kFlat, false, false);
  Register("spheres/closest/embree", Intersector::kEmbree, false, false);
  Register("spheres/shadow/flat", Intersector::kFlat, false, true);
  Register("spheres/shadow/embree", Intersector::kEmbree, false, true);
  Register("triangles/closest/flat", Intersector::kFlat, true, false);
  Register("triangles/closest/embree", Intersector::kEmbree, true, false);
  Register("triangles/shadow/flat", Intersector::kFlat, true, true);
  Register("triangles/shadow/embree", Intersector::kEmbree, true, true);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
