#include "accel/accel.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "accel/cutout_quad_test.h"

namespace rowtrace {
namespace {

// Every test runs against both intersectors: the flat one that small scenes get, and
// Embree's BVH.
class AccelTest : public ::testing::TestWithParam<Intersector> {};

std::string IntersectorLabel(const ::testing::TestParamInfo<Intersector>& info) {
  return info.param == Intersector::kFlat ? "Flat" : "Embree";
}

using AccelCone = AccelTest;
using AccelMesh = AccelTest;
using AccelPacket = AccelTest;
using AccelShadow = AccelTest;
using AccelSphere = AccelTest;

Scene OneSphere(bool inside_only = false) {
  Scene s;
  s.AddMaterial(Material{});
  s.spheres.push_back(Sphere{{0, 0, 5}, 1, 0, inside_only});
  return s;
}

TEST_P(AccelSphere, HitsFrontSurfaceFromOutside) {
  const Scene s = OneSphere();
  const Accel accel(s, GetParam());
  Hit hit;
  ASSERT_TRUE(accel.Intersect(Ray{{0, 0, 0}, {0, 0, 1}}, &hit));
  EXPECT_NEAR(hit.t, 4.0f, 1e-4f);
  EXPECT_EQ(hit.object, 0u);
  EXPECT_LT(Dot(hit.geometric_normal, Vec3f(0, 0, 1)), 0);  // faces the ray
}

TEST_P(AccelSphere, Misses) {
  const Scene s = OneSphere();
  const Accel accel(s, GetParam());
  Hit hit;
  EXPECT_FALSE(accel.Intersect(Ray{{0, 0, 0}, {0, 1, 0}}, &hit));
  EXPECT_FALSE(accel.Intersect(Ray{{1.01f, 0, 0}, {0, 0, 1}}, &hit));       // passes just outside
  EXPECT_FALSE(accel.Intersect(Ray{{0, 0, 0}, {0, 0, 1}, 0, 3.9f}, &hit));  // stops short
  EXPECT_FALSE(hit.valid());
}

TEST_P(AccelSphere, GrazingRayJustInsideHits) {
  const Scene s = OneSphere();
  const Accel accel(s, GetParam());
  Hit hit;
  ASSERT_TRUE(accel.Intersect(Ray{{0.999f, 0, 0}, {0, 0, 1}}, &hit));
  EXPECT_NEAR(hit.t, 5.0f, 0.05f);
}

TEST_P(AccelSphere, FromInsideHitsFarSide) {
  const Scene s = OneSphere();
  const Accel accel(s, GetParam());
  Hit hit;
  ASSERT_TRUE(accel.Intersect(Ray{{0, 0, 5}, {1, 0, 0}, 1e-4f}, &hit));
  EXPECT_NEAR(hit.t, 1.0f, 1e-4f);
  EXPECT_GT(Dot(hit.geometric_normal, Vec3f(1, 0, 0)), 0);  // outward normal, along the ray
}

TEST_P(AccelSphere, InsideOnlyIgnoresOutsideHits) {
  const Scene s = OneSphere(true);
  const Accel accel(s, GetParam());
  Hit hit;
  // From outside the ray passes the near surface and meets the inner side of the far one.
  ASSERT_TRUE(accel.Intersect(Ray{{0, 0, 0}, {0, 0, 1}}, &hit));
  EXPECT_NEAR(hit.t, 6.0f, 1e-4f);
}

TEST_P(AccelCone, CylinderHitMissAndOpenEnds) {
  Scene s;
  s.AddMaterial(Material{});
  s.cones.push_back(Cone{{0, -1, 5}, 0.5f, {0, 1, 5}, 0.5f, 0, false});
  const Accel accel(s, GetParam());
  Hit hit;
  ASSERT_TRUE(accel.Intersect(Ray{{0, 0, 0}, {0, 0, 1}}, &hit));
  EXPECT_NEAR(hit.t, 4.5f, 1e-5f);
  EXPECT_EQ(hit.object, 0u);
  EXPECT_NEAR(Normalize(hit.geometric_normal).z, -1.0f, 1e-5f);
  EXPECT_FALSE(accel.Intersect(Ray{{0, 1.5f, 0}, {0, 0, 1}}, &hit));  // above the top end
  // Looking down the axis through the open end: the ray meets no side.
  EXPECT_FALSE(accel.Intersect(Ray{{0, 5, 5}, {0, -1, 0}}, &hit));
  // From inside, the far wall.
  ASSERT_TRUE(accel.Intersect(Ray{{0, 0, 5}, {1, 0, 0}}, &hit));
  EXPECT_NEAR(hit.t, 0.5f, 1e-5f);
}

TEST_P(AccelCone, ConeRadiusVariesAlongAxis) {
  Scene s;
  s.AddMaterial(Material{});
  s.cones.push_back(Cone{{0, 0, 5}, 1.0f, {0, 2, 5}, 0.0f, 0, false});  // radius 1 - y/2
  const Accel accel(s, GetParam());
  Hit hit;
  ASSERT_TRUE(accel.Intersect(Ray{{0, 1, 0}, {0, 0, 1}}, &hit));
  EXPECT_NEAR(hit.t, 4.5f, 1e-5f);  // radius 0.5 at y = 1
  const Vec3f n = Normalize(hit.geometric_normal);
  EXPECT_GT(n.y, 0.3f);  // the side leans towards the apex
  EXPECT_LT(n.z, -0.8f);
}

// A wide, very flat cone: its slope squared is past a float's range, and its normal once
// came out infinite. The loaders refuse cones this flat; the test still keeps the normal
// finite and pointing along the axis.
TEST_P(AccelCone, AFlatConesNormalIsFinite) {
  Scene s;
  s.AddMaterial(Material{});
  s.cones.push_back(Cone{{0, 0, 0}, 1e5f, {0, 1e-30f, 0}, 0, 0, false});
  const Accel accel(s, GetParam());
  Hit hit;
  ASSERT_TRUE(accel.Intersect(Ray{{3, 1, 0}, {0, -1, 0}}, &hit));
  const Vec3f n = Normalize(hit.geometric_normal);
  ASSERT_TRUE(IsFinite(n));
  EXPECT_NEAR(std::abs(n.y), 1, 1e-4f);
}

TEST_P(AccelCone, InsideOnlySeesOnlyTheInnerWall) {
  Scene s;
  s.AddMaterial(Material{});
  s.cones.push_back(Cone{{0, -1, 5}, 0.5f, {0, 1, 5}, 0.5f, 0, true});
  const Accel accel(s, GetParam());
  Hit hit;
  ASSERT_TRUE(accel.Intersect(Ray{{0, 0, 0}, {0, 0, 1}}, &hit));
  EXPECT_NEAR(hit.t, 5.5f, 1e-5f);
  EXPECT_GT(Dot(hit.geometric_normal, Vec3f(0, 0, -1)), 0);  // inward, facing the ray
}

TEST_P(AccelMesh, TriangleHitBarycentricsAndMiss) {
  Scene s;
  s.AddMaterial(Material{});
  TriangleMesh m;
  m.positions = {{-1, -1, 3}, {1, -1, 3}, {0, 1, 3}};
  m.indices = {0, 1, 2};
  s.meshes.push_back(m);
  const Accel accel(s, GetParam());
  Hit hit;
  ASSERT_TRUE(accel.Intersect(Ray{{0, 0, 0}, {0, 0, 1}}, &hit));
  EXPECT_NEAR(hit.t, 3.0f, 1e-5f);
  EXPECT_EQ(hit.primitive, 0u);
  EXPECT_NEAR(hit.u, 0.25f, 1e-5f);
  EXPECT_NEAR(hit.v, 0.5f, 1e-5f);
  EXPECT_FALSE(accel.Intersect(Ray{{0.9f, 0.9f, 0}, {0, 0, 1}}, &hit));
  // Seen from behind, a triangle is still hit (surfaces are two-sided).
  EXPECT_TRUE(accel.Intersect(Ray{{0, 0, 6}, {0, 0, -1}}, &hit));
}

TEST_P(AccelMesh, ObjectIdsNumberSpheresConesThenMeshes) {
  Scene s;
  s.AddMaterial(Material{});
  s.spheres.push_back(Sphere{{0, 0, 50}, 1, 0, false});
  s.cones.push_back(Cone{{0, -1, 60}, 0.5f, {0, 1, 60}, 0.5f, 0, false});
  TriangleMesh m;
  m.positions = {{-1, -1, 3}, {1, -1, 3}, {0, 1, 3}};
  m.indices = {0, 1, 2};
  s.meshes.push_back(m);
  const Accel accel(s, GetParam());
  Hit hit;
  ASSERT_TRUE(accel.Intersect(Ray{{0, 0, 0}, {0, 0, 1}}, &hit));
  EXPECT_EQ(hit.object, 2u);
  EXPECT_EQ(accel.ObjectCount(), 3u);
}

TEST_P(AccelPacket, MatchesSingleRays) {
  const Scene s = OneSphere();
  const Accel accel(s, GetParam());
  Ray rays[kPacketSize];
  for (int i = 0; i < kPacketSize; ++i) rays[i] = Ray{{-1.4f + 0.4f * i, 0.1f, 0}, {0, 0, 1}};
  Hit packet[kPacketSize];
  accel.IntersectPacket(rays, 6, packet);
  for (int i = 0; i < 6; ++i) {
    Hit single;
    const bool h = accel.Intersect(rays[i], &single);
    EXPECT_EQ(packet[i].valid(), h) << i;
    if (h) {
      EXPECT_EQ(packet[i].t, single.t) << i;
    }
  }
}

// Rays that differ in every field (origin, direction and its length, tnear, tfar), as a
// full packet and a part of one, under each ISA the CPU runs: each lane must answer for its
// own ray, which a lane or a field mixed up where the packet is transposed would not.
TEST_P(AccelPacket, EachLaneAnswersForItsOwnRay) {
  const Scene s = OneSphere();
  Ray rays[kPacketSize];
  float expected[kPacketSize];  // the hit's t, or -1 for none
  for (int i = 0; i < kPacketSize; ++i) {
    const float x = -0.6f + 0.15f * static_cast<float>(i), y = 0.1f;
    const float oz = -static_cast<float>(i), speed = 1 + 0.5f * static_cast<float>(i);
    const float half_chord = std::sqrt(1 - x * x - y * y);
    const float front = (5 - half_chord - oz) / speed, back = (5 + half_chord - oz) / speed;
    // Odd lanes start inside the sphere and see its far side; lane 6 stops short of it.
    rays[i] = Ray{{x, y, oz}, {0, 0, speed}, i % 2 ? (front + back) / 2 : 0.0f, INFINITY};
    expected[i] = i % 2 ? back : front;
    if (i == 6) rays[i].tfar = front / 2, expected[i] = -1;
  }
  const CpuFeatures cpu = DetectCpuFeatures();
  for (Isa isa : kAllIsas) {
    if (!cpu.Has(isa)) continue;
    const Accel accel(s, GetParam(), 0, isa);
    for (int count : {kPacketSize, 5}) {
      Hit hits[kPacketSize];
      RGB passed[kPacketSize];
      accel.IntersectPacket(rays, count, hits);
      accel.TransmittancePacket(rays, count, passed);
      for (int i = 0; i < count; ++i) {
        const bool hit = expected[i] >= 0;
        ASSERT_EQ(hits[i].valid(), hit) << IsaName(isa) << ", " << count << " rays, lane " << i;
        if (hit) {
          EXPECT_NEAR(hits[i].t, expected[i], 1e-4f) << IsaName(isa) << ", lane " << i;
        }
        EXPECT_EQ(passed[i].IsBlack(), hit) << IsaName(isa) << ", lane " << i;
      }
    }
  }
}

// A ray gone NaN or infinite (from a sample already non-finite) misses, in a packet beside
// good rays, where Embree's assertion used to abort the process.
TEST_P(AccelPacket, NonFiniteRaysMissAndSpareTheirNeighbours) {
  const Scene s = OneSphere();
  const Accel accel(s, GetParam());
  Ray rays[4] = {Ray{{0, 0, 0}, {0, 0, 1}}, Ray{{NAN, 0, 0}, {0, 0, 1}},
                 Ray{{0, 0, 0}, {INFINITY, 0, 1}}, Ray{{0, 0, 0}, {0, 0, 1}, 0, NAN}};
  Hit hits[4];
  RGB passed[4];
  accel.IntersectPacket(rays, 4, hits);
  accel.TransmittancePacket(rays, 4, passed);
  ASSERT_TRUE(hits[0].valid());
  EXPECT_NEAR(hits[0].t, 4, 1e-5f);
  EXPECT_TRUE(passed[0].IsBlack());
  for (int i = 1; i < 4; ++i) EXPECT_FALSE(hits[i].valid()) << i;
}

TEST_P(AccelShadow, OpaqueBlocksTransparentFilters) {
  Scene s;
  Material opaque;
  Material glass;
  glass.transmission = RGB(0.5f, 0.8f, 1.0f);
  s.AddMaterial(opaque);
  s.AddMaterial(glass);
  s.spheres.push_back(Sphere{{0, 0, 5}, 1, 1, false});  // glass, crossed twice
  s.spheres.push_back(Sphere{{5, 0, 5}, 1, 0, false});  // opaque
  const Accel accel(s, GetParam());
  const RGB through = accel.Transmittance(Ray{{0, 0, 0}, {0, 0, 1}, 0, 10});
  EXPECT_NEAR(through.r, 0.25f, 1e-6f);
  EXPECT_NEAR(through.g, 0.64f, 1e-6f);
  EXPECT_NEAR(through.b, 1.0f, 1e-6f);
  EXPECT_TRUE(accel.Transmittance(Ray{{5, 0, 0}, {0, 0, 1}, 0, 10}).IsBlack());
  const RGB clear = accel.Transmittance(Ray{{0, 0, 0}, {0, 1, 0}, 0, 10});
  EXPECT_EQ(clear, RGB(1));
  // A shadow ray that ends before the object is not shadowed by it.
  EXPECT_EQ(accel.Transmittance(Ray{{5, 0, 0}, {0, 0, 1}, 0, 3.5f}), RGB(1));
}

// A quad textured with a 2x2 cut-out: opaque on the left column of texels, transparent on
// the right. Closest-hit and shadow rays alike pass through the transparent half.
TEST_P(AccelMesh, CutOutLetsRaysThroughTransparentTexels) {
  Scene s;
  TriangleMesh quad = AddCutOutQuadMaterials(&s);
  s.meshes.push_back(quad);
  TriangleMesh wall = quad;  // behind, opaque, without a cut-out
  for (Vec3f& p : wall.positions) p.z = 6;
  wall.material = 1;
  s.meshes.push_back(wall);
  const Accel accel(s, GetParam());
  Hit hit;
  ASSERT_TRUE(accel.Intersect(Ray{{-0.5f, 0.3f, 0}, {0, 0, 1}}, &hit));
  EXPECT_NEAR(hit.t, 3.0f, 1e-5f);
  ASSERT_TRUE(accel.Intersect(Ray{{0.5f, -0.3f, 0}, {0, 0, 1}}, &hit));
  EXPECT_NEAR(hit.t, 6.0f, 1e-5f);  // through the cut-out, onto the wall
  EXPECT_TRUE(accel.Transmittance(Ray{{-0.5f, 0.3f, 0}, {0, 0, 1}, 0, 5}).IsBlack());
  EXPECT_EQ(accel.Transmittance(Ray{{0.5f, 0.3f, 0}, {0, 0, 1}, 0, 5}), RGB(1));
  // Without texture coordinates a cut-out has nothing to read: the quad is whole.
  s.meshes[0].texcoords.clear();
  const Accel whole(s, GetParam());
  ASSERT_TRUE(whole.Intersect(Ray{{0.5f, -0.3f, 0}, {0, 0, 1}}, &hit));
  EXPECT_NEAR(hit.t, 3.0f, 1e-5f);
}

// Discs (Tachyon's rings and planes) and boxes, which only Embree takes: a ring's hole lets
// rays through, a box is seen from inside as from outside, and transparent ones dim a
// shadow once a crossing.
TEST(AccelDiscAndBox, HitsHolesInsidesAndShadows) {
  Scene s;
  Material glass;
  glass.transmission = RGB(0.5f);
  s.AddMaterial(Material{});
  s.AddMaterial(glass);
  s.discs.push_back(Disc{{0, 0, 5}, {0, 0, 1}, 1, 2, 0});  // a ring around the z axis at z = 5
  s.boxes.push_back(Box{{-1, -1, 10}, {1, 1, 12}, 1});     // a glass box behind it
  const Accel accel(s, Intersector::kFlat);                // Embree's all the same
  EXPECT_EQ(accel.IntersectorName(), "embree");
  Hit hit;
  ASSERT_TRUE(accel.Intersect(Ray{{1.5f, 0, 0}, {0, 0, 1}}, &hit));  // through the ring
  EXPECT_NEAR(hit.t, 5, 1e-5f);
  EXPECT_EQ(hit.object, s.FirstDiscObject());
  EXPECT_NEAR(std::abs(hit.geometric_normal.z), 1, 1e-6f);
  ASSERT_TRUE(accel.Intersect(Ray{{0.5f, 0, 0}, {0, 0, 1}}, &hit));  // through the hole, to the box
  EXPECT_NEAR(hit.t, 10, 1e-5f);
  EXPECT_EQ(hit.object, s.FirstBoxObject());
  EXPECT_EQ(hit.material, 1u);
  EXPECT_EQ(hit.geometric_normal, Vec3f(0, 0, -1));
  ASSERT_TRUE(accel.Intersect(Ray{{0, 0, 11}, {0, 1, 0}}, &hit));  // from inside the box
  EXPECT_NEAR(hit.t, 1, 1e-5f);
  EXPECT_EQ(hit.geometric_normal, Vec3f(0, 1, 0));
  EXPECT_FALSE(accel.Intersect(Ray{{2.5f, 0, 0}, {0, 0, 1}}, &hit));  // past the ring's edge
  // A shadow ray through the hole crosses the glass box twice; one beside it is stopped by
  // the ring.
  const RGB through = accel.Transmittance(Ray{{0.5f, 0, 0}, {0, 0, 1}, 0, 20});
  EXPECT_NEAR(through.g, 0.25f, 1e-6f);
  EXPECT_EQ(accel.Transmittance(Ray{{1.5f, 0, 0}, {0, 0, 1}, 0, 20}), RGB(0));
}

// A plane (a disc of radius kFarDisc) is met outside Embree's tree, by the same rules: the
// nearest hit wins whichever side found it, and a glass plane dims a shadow once.
TEST(AccelDiscAndBox, PlanesMeetRaysLikeAnyOtherObject) {
  Scene s;
  Material glass;
  glass.transmission = RGB(0.5f);
  s.AddMaterial(Material{});
  s.AddMaterial(glass);
  s.spheres.push_back(Sphere{{0, 0, 3}, 1, 0});                    // before the plane
  s.spheres.push_back(Sphere{{5, 0, 12}, 1, 0});                   // behind it
  s.discs.push_back(Disc{{0, 0, 8}, {0, 0, -1}, 0, kFarDisc, 1});  // a glass plane z = 8
  const Accel accel(s);
  Hit hit;
  ASSERT_TRUE(accel.Intersect(Ray{{0, 0, 0}, {0, 0, 1}}, &hit));
  EXPECT_NEAR(hit.t, 2, 1e-5f);
  EXPECT_EQ(hit.object, 0u);
  ASSERT_TRUE(accel.Intersect(Ray{{5, 0, 0}, {0, 0, 1}}, &hit));
  EXPECT_NEAR(hit.t, 8, 1e-4f);
  EXPECT_EQ(hit.object, s.FirstDiscObject());
  EXPECT_EQ(hit.material, 1u);
  EXPECT_NEAR(std::abs(hit.geometric_normal.z), 1, 1e-6f);
  ASSERT_TRUE(accel.Intersect(Ray{{1e6f, -3e6f, 20}, {0, 0, -1}}, &hit));  // far out, from behind
  EXPECT_NEAR(hit.t, 12, 1e-3f);
  EXPECT_FALSE(accel.Intersect(Ray{{5, 0, 0}, {0, 0, 1}, 0, 7.5f}, &hit));  // stops short
  EXPECT_FALSE(accel.Intersect(Ray{{5, 0, 0}, {1, 0, 0}}, &hit));           // along it
  EXPECT_NEAR(accel.Transmittance(Ray{{5, 0, 0}, {0, 0, 1}, 0, 10}).g, 0.5f, 1e-6f);
  EXPECT_EQ(accel.Transmittance(Ray{{5, 0, 0}, {0, 0, 1}, 0, 20}), RGB(0));  // and the sphere
  EXPECT_EQ(accel.Transmittance(Ray{{-5, 0, 0}, {0, 0, 1}, 0, 7}), RGB(1));
}

// A clip group keeps x <= 0.5 of a sphere, a box and a mesh, each in the path of rays
// along +z: a ray at x > 0.5 passes the cut-away front and meets the inside of what is
// left, or nothing; unclipped objects after the group are whole. Shadows: a cut-away
// opaque part casts none, a cut-away transparent part still filters (Tachyon's rule).
TEST(AccelClipGroup, RaysPassWhatThePlanesCutAway) {
  Scene s;
  s.AddMaterial(Material{});
  Material glass;
  glass.transmission = RGB(0.5f);
  s.AddMaterial(glass);
  s.spheres.push_back(Sphere{{0, 0, 10}, 2, 0, false});
  s.spheres.push_back(Sphere{{0, 10, 10}, 2, 0, false});   // outside the group
  s.spheres.push_back(Sphere{{0, -10, 10}, 2, 1, false});  // glass, in the group
  s.boxes.push_back(Box{{-1, 20, 9}, {1, 22, 11}, 0});
  TriangleMesh m;
  m.positions = {{-1, -20, 10}, {1, -20, 10}, {0, -22, 10}};
  m.indices = {0, 1, 2};
  m.material = 0;
  s.meshes.push_back(m);
  s.clip_planes.push_back(ClipPlane{{1, 0, 0}, 0.5f});
  s.clip_ranges.push_back(ClipRange{0, 1, 0, 1});                                  // sphere 0
  s.clip_ranges.push_back(ClipRange{2, s.FirstConeObject(), 0, 1});                // sphere 2
  s.clip_ranges.push_back(ClipRange{s.FirstMeshObject(), s.ObjectCount(), 0, 1});  // mesh, box
  s.Validate();
  const Accel accel(s, Intersector::kFlat);  // Embree's all the same
  EXPECT_EQ(accel.IntersectorName(), "embree");
  Hit hit;
  // Sphere 0: at x = 0 whole; at x = 1 the front (x = 1) is cut, the back too; the ray
  // from x = 0.4 meets the front at z = 10 - sqrt(4 - 0.16).
  ASSERT_TRUE(accel.Intersect(Ray{{0.4f, 0, 0}, {0, 0, 1}}, &hit));
  EXPECT_NEAR(hit.t, 10 - std::sqrt(4 - 0.16f), 1e-4f);
  EXPECT_FALSE(accel.Intersect(Ray{{1, 0, 0}, {0, 0, 1}}, &hit));
  // A ray along -x through the centre: the front at x = 2 is cut, the back at x = -2 kept.
  ASSERT_TRUE(accel.Intersect(Ray{{5, 0, 10}, {-1, 0, 0}}, &hit));
  EXPECT_NEAR(hit.t, 7, 1e-4f);
  EXPECT_EQ(hit.object, 0u);
  // Sphere 1, outside the group, is whole.
  ASSERT_TRUE(accel.Intersect(Ray{{5, 10, 10}, {-1, 0, 0}}, &hit));
  EXPECT_NEAR(hit.t, 3, 1e-4f);
  // The box: from +x its face at x = 1 is cut; the ray goes on to its inside at x = -1.
  ASSERT_TRUE(accel.Intersect(Ray{{5, 21, 10}, {-1, 0, 0}}, &hit));
  EXPECT_NEAR(hit.t, 6, 1e-4f);
  EXPECT_EQ(hit.object, s.FirstBoxObject());
  EXPECT_FALSE(accel.Intersect(Ray{{0.8f, 21, 0}, {0, 0, 1}}, &hit));
  // The mesh's triangle, cut at x > 0.5.
  EXPECT_TRUE(accel.Intersect(Ray{{0, -20.5f, 0}, {0, 0, 1}}, &hit));
  EXPECT_FALSE(accel.Intersect(Ray{{0.7f, -20.2f, 0}, {0, 0, 1}}, &hit));
  // Shadows across the cut-away part at x = 1: the opaque sphere casts none; the glass one
  // filters at both of its (cut-away) surfaces.
  EXPECT_EQ(accel.Transmittance(Ray{{1, 0, 0}, {0, 0, 1}, 0, 20}), RGB(1));
  EXPECT_NEAR(accel.Transmittance(Ray{{1, -10, 0}, {0, 0, 1}, 0, 20}).g, 0.25f, 1e-6f);
  EXPECT_EQ(accel.Transmittance(Ray{{0.8f, 21, 0}, {0, 0, 1}, 0, 20}), RGB(1));
  EXPECT_EQ(accel.Transmittance(Ray{{0, 0, 0}, {0, 0, 1}, 0, 20}), RGB(0));
}

INSTANTIATE_TEST_SUITE_P(Both, AccelCone,
                         ::testing::Values(Intersector::kFlat, Intersector::kEmbree),
                         IntersectorLabel);
INSTANTIATE_TEST_SUITE_P(Both, AccelMesh,
                         ::testing::Values(Intersector::kFlat, Intersector::kEmbree),
                         IntersectorLabel);
INSTANTIATE_TEST_SUITE_P(Both, AccelPacket,
                         ::testing::Values(Intersector::kFlat, Intersector::kEmbree),
                         IntersectorLabel);
INSTANTIATE_TEST_SUITE_P(Both, AccelShadow,
                         ::testing::Values(Intersector::kFlat, Intersector::kEmbree),
                         IntersectorLabel);
INSTANTIATE_TEST_SUITE_P(Both, AccelSphere,
                         ::testing::Values(Intersector::kFlat, Intersector::kEmbree),
                         IntersectorLabel);

}  // namespace
}  // namespace rowtrace
