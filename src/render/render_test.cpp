#include <gtest/gtest.h>

#include <cmath>

#include "accel/accel.h"
#include "cluster/frame.h"
#include "image/image_io.h"
#include "image/metrics.h"
#include "interp/interpolator.h"
#include "render/camera.h"
#include "render/renderer.h"
#include "render/specular_power.h"
#include "scene/builtin_scenes.h"

namespace rowtrace {
namespace {

Image RenderScene(const Scene& scene, int w, int h, int spp, int threads,
                  Intersector intersector = Intersector::kAuto) {
  const Accel accel(scene, intersector);
  RenderSettings rs;
  rs.width = w;
  rs.height = h;
  rs.samples_per_pixel = spp;
  rs.max_depth = scene.max_depth;
  const Renderer renderer(scene, accel, rs);
  const Interpolator bands(renderer, InterpSettings{});
  RunOptions run;
  run.progress = false;
  return RenderFrameLocal(bands, run, threads).pixels.linear;
}

TEST(Camera, CentrePixelLooksAtLookAt) {
  const Scene s = MakeWhittedScene();
  for (auto [w, h] : {std::pair{600, 600}, std::pair{1800, 1200}, std::pair{7, 5}}) {
    const CameraModel cam(s.camera, w, h);
    const Ray r = cam.GenerateRay(0.5f * w, 0.5f * h);
    const Vec3f want = Normalize(s.camera.look_at - s.camera.eye);
    const Vec3f got = Normalize(r.dir);
    EXPECT_NEAR(Dot(want, got), 1.0f, 1e-6f) << w << "x" << h;
    EXPECT_EQ(r.org, s.camera.eye);
  }
}

TEST(Camera, VerticalFieldOfViewAndHandedness) {
  Camera c;
  c.eye = {0, 0, 0};
  c.look_at = {0, 0, 1};
  c.up = {0, 1, 0};
  c.fov_degrees = 90;
  const CameraModel left(c, 200, 100);
  // Top edge of the image is 45 degrees up; the right edge is +x in a left-handed frame.
  const Vec3f top = Normalize(left.GenerateRay(100, 0).dir);
  EXPECT_NEAR(top.y, std::sin(kPi / 4), 1e-6f);
  EXPECT_GT(left.GenerateRay(200, 50).dir.x, 0);
  c.left_handed = false;
  const CameraModel right(c, 200, 100);
  EXPECT_LT(right.GenerateRay(200, 50).dir.x, 0);
  // NFF's convention: the angle spans the centres of the first and last rows.
  c.fov_between_pixel_centres = true;
  const CameraModel nff(c, 100, 100);
  EXPECT_NEAR(Normalize(nff.GenerateRay(50, 0.5f).dir).y, std::sin(kPi / 4), 1e-6f);
}

// A sphere of material `m` far from the eye, lit from the eye, on black; the ambient
// light is `ambient`. It fills 0.5 / (1000 tan 0.05 deg) of the height.
Scene FarSphereLitFromTheEye(const Material& m, RGB ambient) {
  Scene s;
  s.camera = Camera{{0, 0, -1000}, {0, 0, 0}, {0, 1, 0}, 0.1f, false, true};
  s.background = RGB(0);
  s.ambient = ambient;
  s.lights = {{{0, 0, -1000}, RGB(1)}};
  s.AddMaterial(m);
  s.spheres.push_back(Sphere{{0, 0, 0}, 0.5f, 0, false});
  return s;
}

// A white Lambertian sphere lit from the eye: radiance N.L, whose mean over the disc seen
// from far away is the mean of cos(theta) over the projected disc, 2/3.
TEST(Render, AnalyticDiffuseSphere) {
  Material m;
  m.ambient = 0;
  m.diffuse = 1;
  const Scene s = FarSphereLitFromTheEye(m, RGB(0));
  const Accel accel(s);
  RenderSettings rs;
  rs.width = rs.height = 200;
  rs.samples_per_pixel = 1;
  const Renderer renderer(s, accel, rs);
  double sum = 0;
  int n = 0;
  RayStats stats;
  for (int y = 0; y < rs.height; ++y)
    for (int x = 0; x < rs.width; ++x) {
      const PixelResult p = renderer.TracePixel(x, y, &stats);
      if (p.object == 0) {
        sum += p.color.r;
        ++n;
        EXPECT_EQ(p.color.r, p.color.g);
      } else {
        EXPECT_EQ(p.color, RGB(0));
      }
    }
  ASSERT_GT(n, 1000);
  EXPECT_NEAR(sum / n, 2.0 / 3.0, 0.01);
  // The disc's share of the image: pi r^2 over the frame's area.
  const double frame = 2 * 1000 * std::tan(0.05 * kPi / 180.0);
  EXPECT_NEAR(static_cast<double>(n) / (rs.width * rs.height), kPi * 0.25 / (frame * frame), 0.01);
  EXPECT_EQ(stats.primary, static_cast<uint64_t>(rs.width) * rs.height);
  EXPECT_EQ(stats.shadow, static_cast<uint64_t>(n));
}

// A shadow ray is cast only where the light could add something: never for a surface
// with neither diffuse nor specular light, and for a shiny one only near its highlight.
TEST(Render, ShadowRaysOnlyWhereTheLightCanAddLight) {
  Material m;
  m.ambient = 0.25f;
  m.diffuse = 0;
  Scene s = FarSphereLitFromTheEye(m, RGB(1));
  auto render = [&](RayStats* stats, int* on_sphere, RGB* centre) {
    const Accel accel(s);
    RenderSettings rs;
    rs.width = rs.height = 64;
    const Renderer renderer(s, accel, rs);
    *on_sphere = 0;
    for (int y = 0; y < rs.height; ++y)
      for (int x = 0; x < rs.width; ++x) {
        const PixelResult p = renderer.TracePixel(x, y, stats);
        *on_sphere += p.object == 0;
        if (x == rs.width / 2 && y == rs.height / 2) *centre = p.color;
      }
  };
  RayStats matte;
  int hits = 0;
  RGB centre;
  render(&matte, &hits, &centre);
  ASSERT_GT(hits, 1000);
  EXPECT_EQ(matte.shadow, 0u);
  EXPECT_EQ(centre, RGB(0.25f));
  // Phong 200 and the light at the eye: the term is 0 once cos(2 theta)^200 is below the
  // smallest normal float, 2 theta about 50 degrees, so the rim gets no shadow ray.
  s.materials[0].specular = 1;
  s.materials[0].shininess = 200;
  RayStats shiny;
  render(&shiny, &hits, &centre);
  EXPECT_GT(shiny.shadow, 0u);
  EXPECT_LT(shiny.shadow, static_cast<uint64_t>(hits) * 3 / 4);
  EXPECT_GT(centre.r, 0.5f);  // the highlight, on the ambient 0.25
}

// Vertex colours linear in position: interpolated across the triangles, each pixel shows
// the colour of the point it sees, whichever triangle that lies in.
TEST(Render, VertexColoursAreInterpolatedAcrossFaces) {
  Scene s;
  s.camera = Camera{{0, 0, -5}, {0, 0, 0}, {0, 1, 0}, 30, false, true};
  s.background = RGB(0);
  s.ambient = RGB(1);
  Material m;
  m.pigment.color = RGB(0);  // replaced by the vertex colours
  m.ambient = 1;
  m.diffuse = 0;
  s.AddMaterial(m);
  TriangleMesh quad;
  quad.positions = {{-10, -10, 0}, {10, -10, 0}, {10, 10, 0}, {-10, 10, 0}};
  for (const Vec3f& p : quad.positions)
    quad.colors.push_back(RGB(0.5f + p.x / 40, 0.5f + p.y / 40, 0.25f));
  quad.indices = {0, 1, 2, 0, 2, 3};
  s.meshes.push_back(quad);
  const int n = 33;
  const Image img = RenderScene(s, n, n, 1, 1);
  const RGB centre = img.at(n / 2, n / 2);
  EXPECT_NEAR(centre.r, 0.5f, 1e-4f);
  EXPECT_NEAR(centre.g, 0.5f, 1e-4f);
  EXPECT_NEAR(centre.b, 0.25f, 1e-5f);
  // The view spans tan(15 deg) * 5 = 1.34 either side: r and g vary by 1/40 a unit, along x
  // and against the image's rows, alike on either side of the quad's diagonal.
  const RGB left = img.at(0, n / 2), right = img.at(n - 1, n / 2), top = img.at(n / 2, 0);
  EXPECT_NEAR(right.r - left.r, 2 * 1.34f * (n - 1) / n / 40, 2e-3f);
  EXPECT_NEAR(top.g - centre.g, 1.34f * (n - 1) / n / 40, 1e-3f);
  EXPECT_NEAR(left.g, right.g, 1e-5f);
}

// A mirror (material 0: no ambient, no diffuse) filling the view from 5 units away, the
// plane z = 0 seen head on by a vertical field of 30 degrees.
Scene FacingMirror(RGB reflection, RGB background, RGB ambient) {
  Scene s;
  s.camera = Camera{{0, 0, -5}, {0, 0, 0}, {0, 1, 0}, 30, false, true};
  s.background = background;
  s.ambient = ambient;
  Material m;
  m.ambient = 0;
  m.diffuse = 0;
  m.reflection = reflection;
  s.AddMaterial(m);
  TriangleMesh quad;
  quad.positions = {{-10, -10, 0}, {10, -10, 0}, {10, 10, 0}, {-10, 10, 0}};
  quad.indices = {0, 1, 2, 0, 2, 3};
  s.meshes.push_back(quad);
  return s;
}

TEST(Render, MirrorReflectsBackgroundScaled) {
  // Camera looking at a mirror plane (reflection 0.5, no diffuse): every pixel shows half
  // the background colour.
  const Scene s = FacingMirror(RGB(0.5f), RGB(0.2f, 0.4f, 0.6f), RGB(0));
  const Image img = RenderScene(s, 16, 16, 1, 1);
  for (const RGB& c : img.pixels()) {
    EXPECT_NEAR(c.r, 0.1f, 1e-6f);
    EXPECT_NEAR(c.g, 0.2f, 1e-6f);
    EXPECT_NEAR(c.b, 0.3f, 1e-6f);
  }
}

// The path signature tells apart what a mirror shows: one mirror, seen everywhere, reflects
// a ball on the left, the sky between, and a ball on the right.
TEST(Render, SignatureFollowsTheReflectedRay) {
  Scene s = FacingMirror(RGB(0.8f), RGB(0.2f), RGB(1));
  Material matte;
  matte.ambient = 0.5f;
  s.AddMaterial(matte);
  // A ray from the eye that meets the mirror at x comes back to z = -10 at x = 3 x; the
  // view is 32 by 8 pixels, 5.36 by 1.34 units each way on the mirror.
  s.spheres = {{{-6, 0, -10}, 5, 1, false}, {{6, 0, -10}, 5, 1, false}};
  const Accel accel(s);
  RenderSettings rs;
  rs.width = 32;
  rs.height = 8;
  rs.samples_per_pixel = 1;
  rs.max_depth = 2;
  const Renderer renderer(s, accel, rs);
  RayStats stats;
  auto at = [&](int x) { return renderer.TracePixel(x, 4, &stats); };
  const PixelResult left = at(8), left2 = at(10), middle = at(16), right = at(23);
  for (const PixelResult* p : {&left, &left2, &middle, &right}) EXPECT_EQ(p->object, 2u);
  EXPECT_NEAR(left.color.r, 0.4f, 1e-5f);
  EXPECT_NEAR(middle.color.r, 0.16f, 1e-5f);
  EXPECT_EQ(left.signature, left2.signature);
  EXPECT_NE(left.signature, middle.signature);
  EXPECT_NE(left.signature, right.signature);
  EXPECT_NE(middle.signature, right.signature);
}

TEST(Render, GlassSlabConservesEnergyWithFresnel) {
  // A glass sphere in front of a uniform background, no lights: what is not reflected is
  // transmitted, so no pixel may exceed the background, and the sphere barely dims it.
  Scene s;
  s.camera = Camera{{0, 0, -6}, {0, 0, 0}, {0, 1, 0}, 30, false, true};
  s.background = RGB(1);
  s.ambient = RGB(0);
  Material glass;
  glass.ambient = 0;
  glass.diffuse = 0;
  glass.transmission = RGB(1);
  glass.ior = 1.5f;
  glass.fresnel = true;
  s.AddMaterial(glass);
  s.spheres.push_back(Sphere{{0, 0, 0}, 1, 0, false});
  s.max_depth = 12;
  const Image img = RenderScene(s, 32, 32, 1, 1);
  for (const RGB& c : img.pixels()) {
    EXPECT_LE(c.r, 1.0f + 1e-5f);
    EXPECT_GT(c.r, 0.5f);  // a dark pixel would mean energy lost at an interface
  }
}

// The scene with every length times k: camera, lights, objects and checker cells.
Scene ScaledBy(Scene s, float k) {
  s.camera.eye = s.camera.eye * k;
  s.camera.look_at = s.camera.look_at * k;
  for (Light& l : s.lights) l.position = l.position * k;
  for (Material& m : s.materials) m.pigment.cell *= k;
  for (Sphere& sp : s.spheres) {
    sp.center = sp.center * k;
    sp.radius *= k;
  }
  for (Cone& c : s.cones) {
    c.base = c.base * k;
    c.apex = c.apex * k;
    c.base_radius *= k;
    c.apex_radius *= k;
  }
  for (TriangleMesh& m : s.meshes)
    for (Vec3f& p : m.positions) p = p * k;
  return s;
}

Image RenderWith(const Scene& scene, Intersector intersector) {
  return RenderScene(scene, 96, 72, 4, 2, intersector);
}

// Ray offsets and normals follow the scene's size, so a scene modelled in metres of a
// ring, or in millimetres of a city, renders as it would at unit size. Before, whitted
// fell to 25 dB at 1e-4 (offsets too long) and to 11 dB at 1e8 (normals' squared lengths
// overflowing a float), up to whitted's largest coordinate of 50 times 1e10.
TEST(Render, TheImageDoesNotDependOnTheSceneScale) {
  const Scene unit = MakeWhittedScene();
  for (Intersector intersector : {Intersector::kFlat, Intersector::kEmbree}) {
    const Image reference = RenderWith(unit, intersector);
    for (float k : {1e-10f, 1e-4f, 1e-2f, 1e4f, 1e8f, 1e10f}) {
      const ImageComparison c =
          CompareImages(reference, RenderWith(ScaledBy(unit, k), intersector));
      EXPECT_GE(c.psnr, 50) << "scale " << k << (intersector == Intersector::kFlat ? " flat" : "");
      EXPECT_LE(c.pixels_over, 2u) << "scale " << k;
    }
  }
}

// Secondary rays start off a surface by an amount that follows the primitive they leave,
// not the whole scene: a ground plane reaching 100 times further leaves whitted's spheres
// and their shadows as they were. With one offset for the scene (2e-5 of its largest
// coordinate, 0.1 here) 2.9 % of these pixels changed, the spheres' rays starting a tenth
// of a unit off them.
TEST(Render, AFarReachingFloorLeavesNearShadingAlone) {
  Scene near = MakeWhittedScene();
  for (Material& m : near.materials) {  // mirrors would show the floor's new reach
    m.reflection = RGB(0);
    m.transmission = RGB(0);
  }
  Scene far = near;
  for (TriangleMesh& mesh : far.meshes)
    for (Vec3f& p : mesh.positions) p = Vec3f(p.x * 100, p.y, p.z * 100);
  const Image a = RenderWith(near, Intersector::kEmbree), b = RenderWith(far, Intersector::kEmbree);
  // The lower half, away from the horizon, where the far checker aliases.
  int differ = 0, pixels = 0;
  for (int y = a.height() / 2; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x, ++pixels) {
      const Display8 p = ToDisplay8(a.at(x, y)), q = ToDisplay8(b.at(x, y));
      differ += std::max({std::abs(p.r - q.r), std::abs(p.g - q.g), std::abs(p.b - q.b)}) > 8;
    }
  EXPECT_LE(differ, pixels / 100) << differ << " of " << pixels;
}

// A ball resting on a square floor of half-width `reach`, seen from close by: the floor's
// reach lies out of view, but its size set the offset of every ray leaving it.
Scene BallOnFloor(float reach) {
  Scene s;
  s.camera.eye = {0, 3.5f, -3};
  s.camera.look_at = {0, 0.3f, 0};
  s.camera.fov_degrees = 35;  // the floor's edge out of view, even at a reach of 5
  s.lights.push_back(Light{{4, 6, -1}, RGB(1)});
  Material m;
  m.ambient = 0.1f;
  m.diffuse = 0.8f;
  const MaterialId id = s.AddMaterial(m);
  s.spheres.push_back(Sphere{{0, 1, 0}, 1, id});
  TriangleMesh floor;
  floor.positions = {
      {-reach, 0, -reach}, {reach, 0, -reach}, {reach, 0, reach}, {-reach, 0, reach}};
  floor.indices = {0, 2, 1, 0, 3, 2};
  floor.material = id;
  s.meshes.push_back(floor);
  s.Validate();
  return s;
}

// A ray never meets the triangle it leaves again, so a triangle's rays start as close to it
// as its hit points' own rounding allows, whatever its size: the contact shadow under a ball
// on a floor reaching +-50,000 is the one on a floor of +-5. Before, such rays started 4e-6
// of the floor's reach off it, 0.2 here, and the shadow lost its core under the ball.
TEST(Render, AFloorsReachDoesNotMoveItsContactShadows) {
  for (Intersector intersector : {Intersector::kFlat, Intersector::kEmbree}) {
    const Image small = RenderWith(BallOnFloor(5), intersector);
    const Image huge = RenderWith(BallOnFloor(50000), intersector);
    int differ = 0;
    for (int y = 0; y < small.height(); ++y)
      for (int x = 0; x < small.width(); ++x) {
        const Display8 p = ToDisplay8(small.at(x, y)), q = ToDisplay8(huge.at(x, y));
        differ += std::max({std::abs(p.r - q.r), std::abs(p.g - q.g), std::abs(p.b - q.b)}) > 1;
      }
    EXPECT_EQ(differ, 0) << (intersector == Intersector::kFlat ? "flat" : "embree");
  }
}

TEST(Render, ThreadCountDoesNotChangeTheImage) {
  const Scene s = MakeWhittedScene();
  const Image one = RenderScene(s, 120, 90, 4, 1);
  const Image two = RenderScene(s, 120, 90, 4, 2);
  ASSERT_EQ(one.pixels().size(), two.pixels().size());
  for (size_t i = 0; i < one.pixels().size(); ++i)
    ASSERT_EQ(one.pixels()[i], two.pixels()[i]) << "pixel " << i;
}

TEST(Render, SeedChangesOnlyTheJitter) {
  const Scene s = MakeWhittedScene();
  const Accel accel(s);
  RenderSettings a;
  a.width = a.height = 64;
  a.samples_per_pixel = 4;
  RenderSettings b = a;
  b.seed = 99;
  const Renderer ra(s, accel, a), rb(s, accel, b);
  RayStats st;
  int differ = 0;
  for (int x = 0; x < 64; ++x)
    differ += !(ra.TracePixel(x, 40, &st).color == rb.TracePixel(x, 40, &st).color);
  EXPECT_GT(differ, 0);
  EXPECT_EQ(ra.TracePixel(5, 5, &st).color, ra.TracePixel(5, 5, &st).color);
}

TEST(Render, NonFiniteRadianceBecomesBlackAndIsCounted) {
  // Two lights near float's maximum overflow to infinity when their light is added up.
  Scene s;
  s.camera = Camera{{0, 0, -5}, {0, 0, 0}, {0, 1, 0}, 10, false, true};
  s.ambient = RGB(0);
  s.lights = {{{0, 0, -5}, RGB(3e38f)}, {{0, 0.1f, -5}, RGB(3e38f)}};
  Material m;
  m.ambient = 0;
  m.diffuse = 1;
  s.AddMaterial(m);
  s.spheres.push_back(Sphere{{0, 0, 0}, 0.5f, 0, false});
  const Accel accel(s);
  RenderSettings rs;
  rs.width = rs.height = 8;
  const Renderer renderer(s, accel, rs);
  RayStats stats;
  const PixelResult centre = renderer.TracePixel(4, 4, &stats);
  EXPECT_EQ(centre.color, RGB(0));
  EXPECT_EQ(stats.non_finite, 1u);
}

// The committed reference was rendered by this renderer and checked by eye against the
// scene's specification; the tolerance absorbs rounding differences between CPUs (Embree
// picks its SIMD width at run time) but not a change of shading.
TEST(Render, WhittedMatchesReference) {
  const Image ref =
      ReadImage(std::string(ROWTRACE_SOURCE_DIR) + "/tests/data/whitted-160x120-aa4.png");
  const Image img = RenderScene(MakeWhittedScene(), 160, 120, 4, 2);
  ASSERT_EQ(ref.width(), img.width());
  ASSERT_EQ(ref.height(), img.height());
  double se = 0;
  int off_by_more = 0;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) {
      const Display8 a = ToDisplay8(ref.at(x, y)), b = ToDisplay8(img.at(x, y));
      const int d[3] = {a.r - b.r, a.g - b.g, a.b - b.b};
      int worst = 0;
      for (int c : d) {
        se += c * c;
        worst = std::max(worst, std::abs(c));
      }
      off_by_more += worst > 8;
    }
  const double mse = se / (3.0 * img.width() * img.height());
  const double psnr = mse == 0 ? 99 : 10 * std::log10(255.0 * 255.0 / mse);
  EXPECT_GE(psnr, 45.0);
  EXPECT_LE(off_by_more, 20);  // a few edge pixels may flip
}

RenderSettings AdaptiveSettings(int w, int h, int max, int min, float threshold) {
  RenderSettings rs;
  rs.width = w;
  rs.height = h;
  rs.adaptive_max = max;
  rs.adaptive_min = min;
  rs.adaptive_threshold = threshold;
  return rs;
}

TEST(Adaptive, PixelDoesNotDependOnItsCompanions) {
  // The same pixels traced as one run of a row, one by one, and among scattered others:
  // shared corners and packets change, results must not.
  const Scene scene = MakeWhittedScene();
  const Accel accel(scene);
  const Renderer r(scene, accel, AdaptiveSettings(90, 60, 16, 2, 1.0f));
  RayStats stats;
  std::vector<int> xs(90);
  for (int x = 0; x < 90; ++x) xs[x] = x;
  for (int y : {20, 31, 44}) {
    std::vector<PixelResult> row(90);
    r.TracePixels(y, xs.data(), 90, row.data(), &stats);
    for (int x = 0; x < 90; ++x) {
      const PixelResult alone = r.TracePixel(x, y, &stats);
      ASSERT_EQ(alone.color, row[x].color) << x << "," << y;
      ASSERT_EQ(alone.signature, row[x].signature) << x << "," << y;
      ASSERT_EQ(alone.round, row[x].round) << x << "," << y;
    }
    const int scattered[] = {3, 4, 17, 40, 41, 42, 89};
    PixelResult some[7];
    r.TracePixels(y, scattered, 7, some, &stats);
    for (int i = 0; i < 7; ++i) EXPECT_EQ(some[i].color, row[scattered[i]].color) << scattered[i];
  }
}

TEST(Adaptive, EdgesGetMoreSamplesThanFlatRegions) {
  // A diffuse sphere on the background: pixels on its rim must be refined, pixels far
  // from it keep their corners only.
  Scene s;
  s.camera.eye = {0, 0, -5};
  s.camera.look_at = {0, 0, 0};
  s.camera.fov_degrees = 30;
  s.background = RGB(0.2f);
  Material m;
  m.pigment.color = RGB(0.9f, 0.3f, 0.1f);
  s.materials.push_back(m);
  s.spheres.push_back({{0, 0, 0}, 1.0f, 0});
  s.lights.push_back({{-3, 3, -5}, RGB(1)});
  const Accel accel(s);
  const Renderer r(s, accel, AdaptiveSettings(64, 64, 16, 2, 1.0f));
  RayStats stats;
  EXPECT_EQ(r.TracePixel(2, 2, &stats).round, 0);  // background corner
  int refined_on_rim = 0, rim = 0;
  // A pixel's object is its top-left corner's: where it changes from pixel x to x + 1, the
  // rim crosses pixel x.
  for (int x = 0; x + 1 < 64; ++x) {
    const PixelResult p = r.TracePixel(x, 32, &stats);
    const bool background_right = r.TracePixel(x + 1, 32, &stats).object == kNoObject;
    if ((p.object == kNoObject) != background_right) {
      ++rim;
      refined_on_rim += r.RoundSamples(p.round) == 16;
    }
  }
  EXPECT_GE(rim, 2);
  EXPECT_EQ(refined_on_rim, rim);
}

TEST(Adaptive, RoundsDoubleFromTheMinimumToTheMaximum) {
  const Scene scene = MakeWhittedScene();
  const Accel accel(scene);
  const Renderer r(scene, accel, AdaptiveSettings(8, 8, 36, 3, 1.0f));
  EXPECT_EQ(r.RoundSamples(0), 4);  // the corners
  EXPECT_EQ(r.RoundSamples(1), 3);
  EXPECT_EQ(r.RoundSamples(2), 6);
  EXPECT_EQ(r.RoundSamples(4), 24);
  EXPECT_EQ(r.RoundSamples(5), 36);
  EXPECT_EQ(r.RoundSamples(Renderer::kMaxRounds - 1), 36);
}

TEST(Adaptive, ImageIndependentOfThreads) {
  const Scene scene = MakeWhittedScene();
  const Accel accel(scene);
  const Renderer r(scene, accel, AdaptiveSettings(60, 40, 16, 2, 1.0f));
  const Interpolator bands(r, InterpSettings{});
  RunOptions run;
  run.progress = false;
  const Image one = RenderFrameLocal(bands, run, 1).pixels.linear;
  const Image two = RenderFrameLocal(bands, run, 2).pixels.linear;
  ASSERT_EQ(one.pixels(), two.pixels());
}

TEST(Render, MinWeightDropsOnlyFaintRays) {
  // The pile of mirror and glass balls at depth 12: the cut-off must cast fewer secondary
  // rays, change nothing at 0, and change the image by little at POV-Ray's 1/255.
  const Scene scene = MakeImbalanceScene();
  const Accel accel(scene);
  auto render = [&](float min_weight, RayStats* stats) {
    RenderSettings rs;
    rs.width = 60;
    rs.height = 60;
    rs.max_depth = 12;
    rs.min_weight = min_weight;
    const Renderer r(scene, accel, rs);
    Image img(rs.width, rs.height);
    for (int y = 0; y < rs.height; ++y)
      for (int x = 0; x < rs.width; ++x) img.at(x, y) = r.TracePixel(x, y, stats).color;
    return img;
  };
  RayStats all, cut, none;
  const Image full = render(0, &all);
  const Image faint = render(1.0f / 255, &cut);
  EXPECT_LT(cut.secondary, all.secondary * 9 / 10);
  EXPECT_GE(CompareImages(full, faint).psnr, 50.0);
  const Image again = render(0, &none);
  EXPECT_EQ(full.pixels(), again.pixels());
  EXPECT_EQ(none.secondary, all.secondary);
}

// The Phong power against double pow, over bases across (0, 1] (and a little above, where a
// dot product of unit vectors may round) and whole and fractional exponents: within two
// float steps of the true value, 0 where that is below the smallest normal float.
TEST(SpecularPower, WithinTwoFloatStepsOfPow) {
  int checked = 0;
  for (float e :
       {1.0f, 2.0f, 3.0f, 10.0f, 30.0f, 200.0f, 4096.0f, 0.5f, 2.5f, 33.3f, 200.75f, 5000.0f}) {
    for (float x = 1e-6f; x <= 1.0001f; x = x < 1e-3f ? x * 1.37f : x + 0.000731f) {
      const double truth = std::pow(static_cast<double>(x), static_cast<double>(e));
      const float got = SpecularPower(x, e);
      if (truth < 0x1p-126) {  // below the normal floats: 0, whether the thread flushes or not
        EXPECT_EQ(got, 0.0f) << x << "^" << e;
        continue;
      }
      // One float step at truth, in double: a thread that flushes denormals would make the
      // float difference near the smallest normal 0.
      const double step = std::ldexp(1.0, std::ilogb(static_cast<float>(truth)) - 23);
      EXPECT_LE(std::fabs(static_cast<double>(got) - truth), 2.0 * step) << x << "^" << e;
      ++checked;
    }
  }
  EXPECT_GT(checked, 10000);
  EXPECT_EQ(SpecularPower(0.0f, 200.0f), 0.0f);
  EXPECT_EQ(SpecularPower(-0.5f, 2.0f), 0.0f);
  EXPECT_EQ(SpecularPower(0.3f, 0.0f), 1.0f);
  EXPECT_EQ(SpecularPower(1.0f, 200.0f), 1.0f);
}

// The shading skips the power at or below its floor: there it must be 0, and a little above
// it not, so that the floor spares work.
TEST(SpecularPower, ZeroAtOrBelowItsFloor) {
  for (float e : {2.0f, 7.0f, 60.0f, 200.0f, 200.75f, 5000.0f, 1e6f}) {
    const float floor = SpecularPowerFloor(e);
    ASSERT_GT(floor, 0.0f) << e;
    EXPECT_EQ(SpecularPower(floor, e), 0.0f) << e;
    EXPECT_EQ(SpecularPower(floor * 0.999f, e), 0.0f) << e;
    EXPECT_GT(SpecularPower(floor * (1 + 1e-5f), e), 0.0f) << e;
  }
  EXPECT_EQ(SpecularPowerFloor(0.0f), 0.0f);
  EXPECT_EQ(SpecularPowerFloor(0.5f), 0.0f);  // 2^-252, below every float: no floor
}

}  // namespace
}  // namespace rowtrace
