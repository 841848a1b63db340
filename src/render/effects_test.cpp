// The sampled effects of Whitted's shading: ambient occlusion, area lights and the lens.
// Rays are cast by hand at chosen points, so that each figure can be checked against what
// the geometry says it must be.
#include <gtest/gtest.h>

#include <cmath>

#include "accel/accel.h"
#include "cluster/frame.h"
#include "interp/interpolator.h"
#include "render/camera.h"
#include "render/integrator.h"
#include "render/renderer.h"

namespace rowtrace {
namespace {

// A quad of two triangles: the corner, and its two edges.
TriangleMesh Quad(const std::string& name, Vec3f corner, Vec3f e1, Vec3f e2, MaterialId m) {
  TriangleMesh mesh;
  mesh.name = name;
  mesh.positions = {corner, corner + e1, corner + e1 + e2, corner + e2};
  mesh.indices = {0, 1, 2, 0, 2, 3};
  mesh.material = m;
  return mesh;
}

// A white Lambertian floor at y = 0 over [-50, 50]^2, with no ambient light and no lights.
Scene DarkFloor() {
  Scene s;
  s.camera = Camera{{0, 5, -10}, {0, 0, 0}, {0, 1, 0}, 40, false, true};
  s.ambient = RGB(0);
  Material m;
  m.ambient = 0;
  m.diffuse = 1;
  const MaterialId white = s.AddMaterial(m);
  s.meshes.push_back(Quad("floor", {-50, 0, -50}, {0, 0, 100}, {100, 0, 0}, white));
  return s;
}

// The colour a ray straight down onto the floor at (x, z) brings back, as sample `sample`.
RGB Down(const Scene& s, float x, float z, uint32_t sample = 0, uint64_t pixel = 7) {
  s.Validate();
  const Accel accel(s);
  RenderSettings rs;
  rs.max_depth = 1;
  const auto integrator = MakeIntegrator(s, accel, rs);
  const Ray ray{{x, 3, z}, {0, -1, 0}, 0.0f, INFINITY};
  const SampleKey key{pixel, sample};
  Hit hit;
  uint64_t signature;
  RGB color;
  RayStats stats;
  integrator->TracePrimary(&ray, &key, 1, &hit, &signature, &color, &stats);
  EXPECT_TRUE(hit.valid());
  return color;
}

TEST(Occlusion, AnOpenFloorSeesTheWholeSky) {
  Scene s = DarkFloor();
  EXPECT_EQ(Down(s, 1, 2), RGB(0));
  s.occlusion.samples = 64;
  s.occlusion.color = RGB(0.5f, 1, 0.25f);
  EXPECT_EQ(Down(s, 1, 2), RGB(0.5f, 1, 0.25f));
}

// A wall standing on the floor along x = 0: a point at its foot has half of its
// cosine-weighted hemisphere blocked (the wall's plane holds the normal); a point farther
// from it than the occlusion distance has none.
TEST(Occlusion, AWallTakesHalfTheSkyAtItsFootAndNoneBeyondTheDistance) {
  Scene s = DarkFloor();
  s.meshes.push_back(Quad("wall", {0, 0, -5000}, {0, 5000, 0}, {0, 0, 10000}, 0));
  s.occlusion.samples = 1024;
  EXPECT_NEAR(Down(s, 0.001f, 0).r, 0.5f, 0.01f);
  // Unlimited, the wall blocks half the sky from anywhere (it is infinite, almost).
  EXPECT_NEAR(Down(s, 2, 0).r, 0.5f, 0.02f);
  s.occlusion.distance = 1.5f;
  EXPECT_EQ(Down(s, 2, 0), RGB(1));
  // Within the distance, only the rays that reach the wall in time count.
  const float partial = Down(s, 1, 0).r;
  EXPECT_GT(partial, 0.55f);
  EXPECT_LT(partial, 0.95f);
}

TEST(Occlusion, RaysOfOneSampleAreAPureFunctionOfItsKey) {
  Scene s = DarkFloor();
  s.meshes.push_back(Quad("wall", {0, 0, -50}, {0, 50, 0}, {0, 0, 100}, 0));
  s.occlusion.samples = 4;
  s.occlusion.distance = 2;
  const RGB a = Down(s, 0.5f, 0, 3, 11);
  EXPECT_EQ(Down(s, 0.5f, 0, 3, 11), a);
  // Another sample of the pixel, or another pixel, draws other rays: over a few of them
  // the share differs.
  bool differs = false;
  for (uint32_t sample = 0; sample < 8; ++sample)
    differs = differs || Down(s, 0.5f, 0, sample, 11) != a || Down(s, 0.5f, 0, 3, sample) != a;
  EXPECT_TRUE(differs);
}

// A light 10 above the floor at the origin with a disc-shaped blocker of radius 1 at
// height 5 between: a point light casts a sharp shadow of radius 2; an area light of
// radius 1 leaves full shadow within radius 1 of the centre (where no point of the light
// is seen), light as from a point beyond 3, and a penumbra between.
Scene UnderABlocker() {
  Scene s = DarkFloor();
  Material black;
  black.ambient = 0;
  black.diffuse = 0;
  const MaterialId id = s.AddMaterial(black);
  s.spheres.push_back(Sphere{{0, 5, 0}, 1, id, false});
  return s;
}

void ExpectSoftShadow(const Scene& s) {
  // Unblocked: the same light as the point light, N.L at the point (x, 0, 0).
  for (float x : {3.5f, 6.0f}) {
    const float point = 10 / std::sqrt(100 + x * x);
    EXPECT_NEAR(Down(s, x, 0).r, point, 0.02f * point) << x;
  }
  EXPECT_EQ(Down(s, 0.2f, 0), RGB(0));
  // The penumbra darkens towards the centre, neither black nor fully lit.
  float last = 1;
  for (float x : {2.8f, 2.4f, 2.0f, 1.6f, 1.2f}) {
    const float v = Down(s, x, 0).r;
    EXPECT_GT(v, 0) << x;
    EXPECT_LT(v, 0.98f * 10 / std::sqrt(100 + x * x)) << x;
    EXPECT_LT(v, last) << x;
    last = v;
  }
}

TEST(AreaLight, ASphereLightCastsAPenumbraAroundAnUmbra) {
  Scene s = UnderABlocker();
  Light l;
  l.position = {0, 10, 0};
  EXPECT_EQ(Down(s, 1.9f, 0), RGB(0));  // a point light: hard
  l.kind = LightKind::kSphere;
  l.radius = 1;
  l.samples = 256;
  s.lights = {l};
  ExpectSoftShadow(s);
}

TEST(AreaLight, AQuadLightCastsAPenumbraAroundAnUmbra) {
  Scene s = UnderABlocker();
  Light l;
  l.position = {0, 10, 0};
  l.kind = LightKind::kQuad;
  // A square of side 1.6: about the disc of radius 1's area, and within it.
  l.edge1 = {1.6f, 0, 0};
  l.edge2 = {0, 0, 1.6f};
  l.samples = 256;
  s.lights = {l};
  ExpectSoftShadow(s);
}

TEST(AreaLight, DirectScaleScalesTheLightsAndNotTheSky) {
  Scene s = UnderABlocker();
  Light l;
  l.position = {0, 10, 0};
  l.kind = LightKind::kSphere;
  l.radius = 1;
  l.samples = 16;
  s.lights = {l};
  const RGB lit = Down(s, 5, 0);
  s.occlusion.direct_scale = 0.5f;
  EXPECT_FLOAT_EQ(Down(s, 5, 0).r, 0.5f * lit.r);
}

TEST(DepthOfField, LensRaysMeetOnThePlaneInFocus) {
  Camera c;
  c.eye = {1, 2, 3};
  c.look_at = {1, 2, 13};
  c.fov_degrees = 30;
  c.aperture = 0.5f;
  c.focal_distance = 6;
  const CameraModel cam(c, 64, 48);
  EXPECT_TRUE(cam.HasLens());
  EXPECT_FALSE(cam.CentralProjection());
  Camera pinhole = c;
  pinhole.aperture = 0;
  const CameraModel through(pinhole, 64, 48);
  const Ray centre = through.GenerateRay(10.5f, 40.25f);
  const Vec3f focus = centre.org + centre.dir * 6.0f;  // dir is 1 long along the view
  // The lens's centre is the pinhole's ray: one sample a pixel takes it.
  const Ray middle = cam.GenerateRay(10.5f, 40.25f, 0.5f, 0.5f);
  EXPECT_EQ(middle.org, c.eye);
  EXPECT_NEAR(Length(Normalize(middle.dir) - Normalize(centre.dir)), 0.0f, 1e-6f);
  for (auto [u, v] : {std::pair{0.0f, 0.0f}, std::pair{0.9f, 0.3f}, std::pair{0.5f, 0.99f}}) {
    const Ray r = cam.GenerateRay(10.5f, 40.25f, u, v);
    EXPECT_NEAR(Length(r.org + r.dir - focus), 0.0f, 1e-4f);
    // On the lens: the disc of diameter `aperture` about the eye, across the view.
    EXPECT_NEAR(r.org.z, 3.0f, 1e-6f);
    EXPECT_LE(Length(r.org - c.eye), 0.25f + 1e-6f);
  }
  // The square's edge maps to the disc's rim, so the lens is used whole.
  EXPECT_NEAR(Length(cam.GenerateRay(10.5f, 40.25f, 1.0f, 0.5f).org - c.eye), 0.25f, 1e-6f);
  EXPECT_NEAR(Length(cam.GenerateRay(10.5f, 40.25f, 0.5f, 0.0f).org - c.eye), 0.25f, 1e-6f);
}

Image Render(const Scene& scene, int spp, int threads) {
  const Accel accel(scene);
  RenderSettings rs;
  rs.width = 48;
  rs.height = 32;
  rs.samples_per_pixel = spp;
  rs.max_depth = 3;
  const Renderer renderer(scene, accel, rs);
  const Interpolator bands(renderer, InterpSettings{});
  RunOptions run;
  run.progress = false;
  return RenderFrameLocal(bands, run, threads).pixels.linear;
}

// A pixel's lens point is its own: with the focus on the floor's far end, what lies near
// is blurred, and each pixel's samples still give the same image on any threads.
TEST(DepthOfField, BlursWhatLiesOffThePlaneInFocusAndNotThreads) {
  Scene s = UnderABlocker();
  s.camera = Camera{{0, 4, -8}, {0, 3, 0}, {0, 1, 0}, 50, false, true};
  s.background = RGB(1);
  s.lights = {Light{}};
  s.lights[0].position = {3, 20, -5};
  const Image sharp = Render(s, 16, 1);
  float fx, fy;
  ASSERT_TRUE(CameraModel(s.camera, 48, 32).Project({0, 5, 0}, &fx, &fy));
  const int row = static_cast<int>(fy);
  s.camera.aperture = 4;
  s.camera.focal_distance = 30;
  const Image blurred = Render(s, 16, 1);
  const Image two = Render(s, 16, 2);
  ASSERT_EQ(blurred.pixels().size(), two.pixels().size());
  for (size_t i = 0; i < blurred.pixels().size(); ++i)
    ASSERT_EQ(blurred.pixels()[i], two.pixels()[i]) << "pixel " << i;
  // The black ball against the white sky: its sharp outline has pure black and pure white
  // neighbours across it; blurred, the row through its centre has no pure black left.
  const int w = 48;
  auto darkest = [&](const Image& im) {
    float lo = 1e9f;
    for (int x = 0; x < w; ++x) lo = std::min(lo, im.pixels()[static_cast<size_t>(row * w + x)].r);
    return lo;
  };
  EXPECT_EQ(darkest(sharp), 0.0f);
  EXPECT_GT(darkest(blurred), 0.02f);
}

}  // namespace
}  // namespace rowtrace

namespace rowtrace {
namespace {

// Adaptive sampling on a noisy image: corners that agree say nothing of the occlusion's
// noise inside a pixel, so every pixel takes its first round, and its error estimate
// decides; without occlusion the same flat floor stops at its corners.
TEST(Occlusion, AdaptiveSamplingRefinesEveryPixelOfANoisyImage) {
  Scene s = DarkFloor();
  s.lights = {Light{}};
  s.lights[0].position = {0, 10, 0};
  const auto rounds = [&](const Scene& scene) {
    const Accel accel(scene);
    RenderSettings rs;
    rs.width = 16;
    rs.height = 12;
    rs.adaptive_max = 16;
    rs.adaptive_min = 2;
    rs.adaptive_threshold = 4;
    const Renderer renderer(scene, accel, rs);
    int refined = 0;
    RayStats stats;
    for (int y = 0; y < rs.height; ++y)
      for (int x = 0; x < rs.width; ++x) refined += renderer.TracePixel(x, y, &stats).round > 0;
    return refined;
  };
  EXPECT_LT(rounds(s), 16 * 12 * 3 / 4);
  s.meshes.push_back(Quad("wall", {0, 0, -50}, {0, 50, 0}, {0, 0, 100}, 0));
  s.occlusion.samples = 4;
  EXPECT_EQ(rounds(s), 16 * 12);
}

}  // namespace
}  // namespace rowtrace

namespace rowtrace {
namespace {

// --similar surface compares signatures alone, so they must tell a checker's cells apart.
TEST(Signatures, TellCheckerCellsApartWhenAskedTo) {
  Scene s = DarkFloor();
  s.materials[0].pigment.checker_other = RGB(0.2f);
  s.materials[0].pigment.cell = 1;
  const Accel accel(s);
  const auto signature = [&](bool cells, float x) {
    RenderSettings rs;
    rs.max_depth = 1;
    rs.checker_cells_in_signatures = cells;
    const auto integrator = MakeIntegrator(s, accel, rs);
    const Ray ray{{x, 3, 0.5f}, {0, -1, 0}, 0.0f, INFINITY};
    const SampleKey key;
    Hit hit;
    uint64_t sig;
    RGB color;
    RayStats stats;
    integrator->TracePrimary(&ray, &key, 1, &hit, &sig, &color, &stats);
    return sig;
  };
  EXPECT_EQ(signature(false, 0.5f), signature(false, 1.5f));
  EXPECT_NE(signature(true, 0.5f), signature(true, 1.5f));
  EXPECT_EQ(signature(true, 0.5f), signature(true, 0.25f));  // one cell
}

}  // namespace
}  // namespace rowtrace
