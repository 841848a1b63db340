#include "accel/flat_intersector.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "accel/accel.h"
#include "accel/isa.h"

namespace rowtrace {
namespace {

void AddBox(Scene* s, const Vec3f& lo, const Vec3f& hi, MaterialId material) {
  TriangleMesh box;
  box.material = material;
  for (int i = 0; i < 8; ++i)
    box.positions.push_back(Vec3f(i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z));
  // Two triangles per face, each face split along a different diagonal than its neighbour.
  const uint32_t faces[6][4] = {{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1},
                                {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};
  for (const auto& f : faces)
    box.indices.insert(box.indices.end(), {f[0], f[1], f[2], f[0], f[2], f[3]});
  s->meshes.push_back(box);
}

// Thirteen primitives of every kind: plain, inside-only and transparent spheres, a cylinder
// and a cone (one transparent), and a closed box of twelve triangles.
Scene MixedScene() {
  Scene s;
  Material opaque;
  Material glass;
  glass.transmission = RGB(0.6f, 0.7f, 0.9f);
  Material tinted;
  tinted.transmission = RGB(0.9f, 0.5f, 0.5f);
  const MaterialId o = s.AddMaterial(opaque), g = s.AddMaterial(glass), t = s.AddMaterial(tinted);
  s.spheres = {{{0, 0, 0}, 1, o, false},
               {{2.5f, 0.5f, 0}, 0.8f, g, false},
               {{-2, 1, 1}, 6, o, true},
               {{0, 2.2f, -1}, 0.5f, t, false}};
  s.cones = {{{-1.5f, -1, -1}, 0.4f, {-1.5f, 2, -1}, 0.4f, o, false},
             {{1, -1, 2}, 0.7f, {1.5f, 1.5f, 2}, 0.1f, t, false}};
  AddBox(&s, {-0.5f, -1.8f, 1.2f}, {0.7f, -0.6f, 2.4f}, g);
  return s;
}

Ray RandomRay(std::mt19937& rng) {
  std::uniform_real_distribution<float> pos(-4, 4), unit(-1, 1), len(0.5f, 12);
  Vec3f dir;
  do dir = Vec3f(unit(rng), unit(rng), unit(rng));
  while (Dot(dir, dir) < 1e-2f || Dot(dir, dir) > 1);
  // Unnormalised directions on purpose: t is in units of |dir|.
  dir = dir * (0.5f + std::abs(unit(rng)));
  const bool segment = rng() % 2;
  return Ray{Vec3f(pos(rng), pos(rng), pos(rng)), dir, 0.0f, segment ? len(rng) : INFINITY};
}

TEST(FlatIntersector, ChosenForSmallScenesOnly) {
  Scene s;
  s.AddMaterial(Material{});
  TriangleMesh quad;
  quad.positions = {{-1, 0, -1}, {1, 0, -1}, {1, 0, 1}, {-1, 0, 1}};
  quad.indices = {0, 1, 2, 0, 2, 3};
  s.meshes.push_back(quad);
  for (int i = 0; i < 12; ++i) s.spheres.push_back(Sphere{{0, 10, 0}, 0.1f, 0, false});
  ASSERT_TRUE(FlatIntersector::Suits(s));  // 12 spheres and 2 triangles: cost 16
  EXPECT_EQ(Accel(s).IntersectorName(), "flat");
  EXPECT_EQ(Accel(s, Intersector::kEmbree).IntersectorName(), "embree");
  s.spheres.push_back(Sphere{{0, 10, 0}, 0.1f, 0, false});
  EXPECT_FALSE(FlatIntersector::Suits(s));
  EXPECT_EQ(Accel(s).IntersectorName(), "embree");
  EXPECT_EQ(Accel(s, Intersector::kFlat).IntersectorName(), "flat");
  s.spheres.resize(8);
  s.cones.push_back(Cone{});
  EXPECT_FALSE(FlatIntersector::Suits(s));  // a cone weighs eight spheres
}

TEST(FlatIntersector, AgreesWithEmbreeOnRandomRays) {
  const Scene s = MixedScene();
  const Accel flat(s, Intersector::kFlat), bvh(s, Intersector::kEmbree);
  std::mt19937 rng(7);
  int rays = 0, hits = 0, object_differs = 0, shadow_differs = 0, transparent_shadows = 0;
  for (int packet = 0; packet < 4000; ++packet) {
    Ray r[kPacketSize];
    const int n = 1 + packet % kPacketSize;  // partial packets too
    for (int i = 0; i < n; ++i) r[i] = RandomRay(rng);
    Hit a[kPacketSize], b[kPacketSize];
    flat.IntersectPacket(r, n, a);
    bvh.IntersectPacket(r, n, b);
    RGB ta[kPacketSize], tb[kPacketSize];
    flat.TransmittancePacket(r, n, ta);
    bvh.TransmittancePacket(r, n, tb);
    for (int i = 0; i < n; ++i) {
      ++rays;
      hits += a[i].valid();
      if (a[i].object != b[i].object || a[i].primitive != b[i].primitive) {
        ++object_differs;
      } else if (a[i].valid()) {
        EXPECT_NEAR(a[i].t, b[i].t, 1e-4f * std::max(1.0f, b[i].t));
        EXPECT_EQ(a[i].material, b[i].material);
        EXPECT_GT(Dot(Normalize(a[i].geometric_normal), Normalize(b[i].geometric_normal)), 0.999f);
        if (a[i].object == 6) {  // the box: barycentrics too
          EXPECT_NEAR(a[i].u, b[i].u, 1e-4f);
          EXPECT_NEAR(a[i].v, b[i].v, 1e-4f);
        }
      }
      const bool partial = !ta[i].IsBlack() && ta[i] != RGB(1);
      transparent_shadows += partial;
      if (std::abs(ta[i].r - tb[i].r) > 1e-6f || std::abs(ta[i].g - tb[i].g) > 1e-6f ||
          std::abs(ta[i].b - tb[i].b) > 1e-6f)
        ++shadow_differs;
    }
  }
  // The scene is busy: most rays hit, many shadows pass through glass.
  EXPECT_GT(hits, rays / 2);
  EXPECT_GT(transparent_shadows, rays / 100);
  // Only rays that graze an edge may be decided differently by the two float tests.
  EXPECT_LE(object_differs, rays / 1000) << "of " << rays;
  EXPECT_LE(shadow_differs, rays / 1000) << "of " << rays;
}

TEST(FlatIntersector, NoRaySlipsThroughSharedEdges) {
  // From inside a closed box every ray must hit it, including rays aimed exactly at the
  // edges where two of its triangles meet. (At a corner, where several meet, a float test
  // may still miss, as Embree's own does unless it is built robust.)
  Scene s;
  s.AddMaterial(Material{});
  AddBox(&s, {-1, -1, -1}, {1, 1, 1}, 0);
  const Accel flat(s, Intersector::kFlat);
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> coord(-4, 4);
  int missed = 0;
  for (int k = 0; k < 20000; ++k) {
    // Points on the box's edges and face diagonals, on a grid of quarters.
    Vec3f target(coord(rng) / 4.0f, coord(rng) / 4.0f, coord(rng) / 4.0f);
    const int axis = k % 3;
    (axis == 0 ? target.x : axis == 1 ? target.y : target.z) = (k & 8) ? 1.0f : -1.0f;
    if (k & 16) (axis == 0 ? target.y : target.x) = target.z;  // onto a diagonal
    if (std::abs(target.x) == 1 && std::abs(target.y) == 1 && std::abs(target.z) == 1) continue;
    const Vec3f org(coord(rng) / 9.0f, coord(rng) / 9.0f, coord(rng) / 9.0f);
    Hit hit;
    if (!flat.Intersect(Ray{org, target - org}, &hit)) ++missed;
    EXPECT_TRUE(flat.Transmittance(Ray{org, target - org, 0, 2}).IsBlack());
  }
  EXPECT_EQ(missed, 0);
}

}  // namespace
}  // namespace rowtrace

namespace rowtrace {
namespace {

bool SameBits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Every ISA this CPU runs gives the flat intersector's answers to the bit: ranks on CPUs of
// different generations must trace the same image.
TEST(FlatIntersector, EveryIsaGivesTheSameBits) {
  const CpuFeatures cpu = DetectCpuFeatures();
  ASSERT_TRUE(cpu.sse42);
  const Scene s = MixedScene();
  const FlatIntersector reference(s, Isa::kSse42);
  int compared = 0;
  for (Isa isa : kAllIsas) {
    if (isa == Isa::kSse42 || !cpu.Has(isa)) continue;
    const FlatIntersector flat(s, isa);
    std::mt19937 rng(11);
    for (int packet = 0; packet < 3000; ++packet) {
      Ray r[kPacketSize];
      const int n = 1 + packet % kPacketSize;
      for (int i = 0; i < n; ++i) r[i] = RandomRay(rng);
      Hit a[kPacketSize], b[kPacketSize];
      reference.IntersectPacket(r, n, a);
      flat.IntersectPacket(r, n, b);
      RGB ta[kPacketSize], tb[kPacketSize];
      reference.TransmittancePacket(r, n, ta);
      flat.TransmittancePacket(r, n, tb);
      for (int i = 0; i < n; ++i) {
        ASSERT_EQ(a[i].object, b[i].object) << IsaName(isa) << ", packet " << packet;
        ASSERT_EQ(a[i].primitive, b[i].primitive);
        ASSERT_TRUE(SameBits(a[i].t, b[i].t) && SameBits(a[i].u, b[i].u) &&
                    SameBits(a[i].v, b[i].v))
            << IsaName(isa) << ", packet " << packet << ", lane " << i;
        ASSERT_TRUE(SameBits(a[i].geometric_normal.x, b[i].geometric_normal.x) &&
                    SameBits(a[i].geometric_normal.y, b[i].geometric_normal.y) &&
                    SameBits(a[i].geometric_normal.z, b[i].geometric_normal.z));
        ASSERT_TRUE(SameBits(ta[i].r, tb[i].r) && SameBits(ta[i].g, tb[i].g) &&
                    SameBits(ta[i].b, tb[i].b));
        ++compared;
      }
    }
  }
  if (compared == 0) GTEST_SKIP() << "this CPU runs SSE4.2 only";
}

}  // namespace
}  // namespace rowtrace
