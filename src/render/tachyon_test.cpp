// Tachyon's shading against its formulas (docs/scene-format.md, "Tachyon"), on scenes in
// its language; tests/tachyon_examples.sh holds it against Tachyon itself.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "accel/accel.h"
#include "cluster/frame.h"
#include "core/color.h"
#include "interp/interpolator.h"
#include "render/renderer.h"
#include "scene/load_scene.h"

namespace rowtrace {
namespace {

// The scene of Tachyon text `text`, checked.
Scene CheckedScene(const std::string& text) {
  SceneFiles files({{"s.dat", text}});
  Scene scene = LoadTachyonScene("s.dat", files);
  scene.Validate();
  return scene;
}

// The scene's own size and depth, at `spp` samples a pixel.
RenderSettings SettingsOf(const Scene& scene, int spp) {
  RenderSettings rs;
  rs.width = scene.width;
  rs.height = scene.height;
  rs.samples_per_pixel = spp;
  rs.max_depth = scene.max_depth;
  return rs;
}

// The scene's image as 8-bit display values, one sample a pixel, without interpolation.
std::vector<Display8> Render(const std::string& text) {
  const Scene scene = CheckedScene(text);
  const Accel accel(scene, Intersector::kAuto);
  const RenderSettings rs = SettingsOf(scene, 1);
  const Renderer renderer(scene, accel, rs);
  InterpSettings interp;
  interp.step = 1;
  const Interpolator bands(renderer, interp);
  RunOptions run;
  run.progress = false;
  const Image image = RenderFrameLocal(bands, run, 1).pixels.linear;
  std::vector<Display8> out;
  for (const RGB& c : image.pixels()) out.push_back(ToDisplay8(c));
  return out;
}

// Tachyon's 8-bit value of a channel: truncated, not rounded.
uint8_t Tachyon8(double c) { return static_cast<uint8_t>(std::clamp(c * 255.0, 0.0, 255.0)); }

// A 9 x 9 image of a camera at the origin looking down +z. Tachyon's pixels sample half a
// pixel right of and above their centres: the middle pixel (4, 4) looks along kMiddle.
std::string Scene9(const std::string& body) {
  return "BEGIN_SCENE RESOLUTION 9 9\n"
         "CAMERA ZOOM 1 ASPECTRATIO 1 ANTIALIASING 0 RAYDEPTH 4 CENTER 0 0 0 VIEWDIR 0 0 1 "
         "UPDIR 0 1 0 END_CAMERA\n"
         "BACKGROUND 0.2 0.4 0.6\n" +
         body + "END_SCENE\n";
}
constexpr int kMiddle = 4 * 9 + 4;
const std::string kMatte =
    "TEXTURE AMBIENT 0.2 DIFFUSE 0.5 SPECULAR 0 OPACITY 1 COLOR 0.8 0.6 0.4 TEXFUNC 0\n";
const std::string kBall = "SPHERE CENTER 0 0 5 RAD 1 " + kMatte;

// Where the middle pixel's ray meets kBall, and the normal there, in double.
struct Point {
  double p[3], n[3];
};
Point MiddleHit() {
  const double off = -0.5 + 5.0 / 9;
  const double len = std::sqrt(2 * off * off + 1);
  const double d[3] = {off / len, off / len, 1 / len};
  const double b = 5 * d[2];
  const double t = b - std::sqrt(b * b - 25 + 1);
  Point h;
  for (int k = 0; k < 3; ++k) h.p[k] = t * d[k];
  h.n[0] = h.p[0], h.n[1] = h.p[1], h.n[2] = h.p[2] - 5;
  return h;
}

TEST(TachyonShading, AmbientPlusDiffuseTimesTheColour) {
  // A light from behind the eye, along +z.
  const auto img = Render(Scene9("DIRECTIONAL_LIGHT DIRECTION 0 0 1 COLOR 1 1 1\n" + kBall));
  const double nl = -MiddleHit().n[2];
  EXPECT_NEAR(img[kMiddle].r, Tachyon8(0.8 * (0.2 + 0.5 * nl)), 1);
  EXPECT_NEAR(img[kMiddle].g, Tachyon8(0.6 * (0.2 + 0.5 * nl)), 1);
  EXPECT_NEAR(img[kMiddle].b, Tachyon8(0.4 * (0.2 + 0.5 * nl)), 1);
  // The corner misses: the background, as given.
  EXPECT_EQ(img[0], (Display8{Tachyon8(0.2), Tachyon8(0.4), Tachyon8(0.6)}));
}

TEST(TachyonShading, AttenuationAndShadowsDimOnlyTheDiffuseLight) {
  // A point light above the sphere's front, fading as 1 / (1 + d / 4); a small sphere
  // halfway between it and the middle pixel's point, opaque, or letting 0.75 through at
  // each of the two surfaces the shadow ray crosses.
  const std::string light =
      "LIGHT CENTER 0 4 4 RAD 0 ATTENUATION CONSTANT 1 LINEAR 0.25 QUADRATIC 0 COLOR 1 1 1\n";
  const Point h = MiddleHit();
  const double v[3] = {-h.p[0], 4 - h.p[1], 4 - h.p[2]};
  const double len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  const double nl = (h.n[0] * v[0] + h.n[1] * v[1] + h.n[2] * v[2]) / len;
  const double light_share = nl / (1 + 0.25 * len);
  ASSERT_GT(light_share, 0.1);
  auto blocker = [&](const std::string& opacity) {
    char at[96];
    std::snprintf(at, sizeof at, "SPHERE CENTER %.6f %.6f %.6f RAD 0.1 ", h.p[0] + v[0] / 2,
                  h.p[1] + v[1] / 2, h.p[2] + v[2] / 2);
    return at + ("TEXTURE AMBIENT 0 DIFFUSE 0 SPECULAR 0 OPACITY " + opacity +
                 " COLOR 1 1 1 TEXFUNC 0\n");
  };
  EXPECT_NEAR(Render(Scene9(light + kBall))[kMiddle].r, Tachyon8(0.8 * (0.2 + 0.5 * light_share)),
              1);
  EXPECT_NEAR(Render(Scene9(light + kBall + blocker("1")))[kMiddle].r, Tachyon8(0.8 * 0.2), 1);
  EXPECT_NEAR(Render(Scene9(light + kBall + blocker("0.25")))[kMiddle].r,
              Tachyon8(0.8 * (0.2 + 0.5 * light_share * 0.75 * 0.75)), 1);
}

TEST(TachyonShading, MirrorAddsTheReflectedColourAndFogBlendsToItsColour) {
  // A mirror (SPECULAR 0.5) facing the camera reflects the background behind the eye.
  const auto mirror = Render(Scene9(
      "PLANE CENTER 0 0 5 NORMAL 0 0 -1 TEXTURE AMBIENT 0.2 DIFFUSE 0 SPECULAR 0.5 OPACITY 1 "
      "COLOR 1 1 1 TEXFUNC 0\n"));
  EXPECT_NEAR(mirror[kMiddle].b, Tachyon8(0.2 + 0.5 * 0.6), 1);
  // Linear fog from 0 to 10: at distance 5 the colour is half the fog's.
  const auto fogged = Render(
      Scene9("FOG LINEAR START 0 END 10 DENSITY 1 COLOR 1 1 1\n"
             "PLANE CENTER 0 0 5 NORMAL 0 0 -1 TEXTURE AMBIENT 1 DIFFUSE 0 SPECULAR 0 OPACITY 1 "
             "COLOR 0 0 0 TEXFUNC 0\n"));
  EXPECT_NEAR(fogged[kMiddle].r, Tachyon8(0.5), 2);
}

}  // namespace
}  // namespace rowtrace

namespace rowtrace {
namespace {

// The middle pixel's colour at `spp` samples a pixel.
RGB MiddleAt(const std::string& text, int spp) {
  const Scene scene = CheckedScene(text);
  const Accel accel(scene, Intersector::kAuto);
  const Renderer renderer(scene, accel, SettingsOf(scene, spp));
  RayStats stats;
  return renderer.TracePixel(4, 4, &stats).color;
}

// An open plane under Tachyon's ambient occlusion sees the whole sky of AMBIENT_COLOR. Four
// directions a sample estimate it roughly, the same four in every pixel, as Tachyon's;
// each further sample of a pixel takes the next four, as Tachyon's does, so the pixel's
// mean converges on the sky. The sky is dim, so that every sample stays on the straight
// part of the display curve (v / 12.92 below 0.04045), where a mean is a mean; Tachyon's
// 8-bit truncation takes half a step off on average.
TEST(TachyonShading, AmbientOcclusionTakesNewDirectionsForEachSampleOfAPixel) {
  const std::string scene = Scene9(
      "SHADER_MODE FULL AMBIENT_OCCLUSION AMBIENT_COLOR 0.02 0.02 0.02 RESCALE_DIRECT 1 "
      "SAMPLES 4 END_SHADER_MODE\n"
      "PLANE CENTER 0 0 5 NORMAL 0 0 -1 "
      "TEXTURE AMBIENT 0 DIFFUSE 1 SPECULAR 0 OPACITY 1 COLOR 1 1 1 TEXFUNC 0\n");
  const double sky = (0.02 * 255 - 0.5) / (255 * 12.92);
  const double one = MiddleAt(scene, 1).r;
  const double many = MiddleAt(scene, 256).r;
  EXPECT_GT(std::abs(one - sky), 0.06 * sky) << one;  // four directions: a rough estimate
  EXPECT_LT(std::abs(many - sky), 0.03 * sky) << many;
}

}  // namespace
}  // namespace rowtrace
