#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <thread>
#include <vector>

#include "accel/accel.h"
#include "accel/cutout_quad_test.h"
#include "scene/animation.h"

namespace rowtrace {
namespace {

// A closed sphere-like mesh of 2 * segments * (rings - 1) triangles.
TriangleMesh BallMesh(const Vec3f& centre, float radius, MaterialId material) {
  TriangleMesh m;
  const int rings = 10, segments = 20;
  m.material = material;
  m.positions.push_back(centre + Vec3f(0, radius, 0));
  for (int i = 1; i < rings; ++i) {
    const double theta = M_PI * i / rings;
    for (int j = 0; j < segments; ++j) {
      const double phi = 2 * M_PI * j / segments;
      m.positions.push_back(centre +
                            Vec3f(static_cast<float>(radius * std::sin(theta) * std::cos(phi)),
                                  static_cast<float>(radius * std::cos(theta)),
                                  static_cast<float>(radius * std::sin(theta) * std::sin(phi))));
    }
  }
  m.positions.push_back(centre - Vec3f(0, radius, 0));
  const uint32_t bottom = static_cast<uint32_t>(m.positions.size() - 1);
  auto at = [](int ring, int seg) {
    return static_cast<uint32_t>(1 + (ring - 1) * segments + seg % segments);
  };
  for (int j = 0; j < segments; ++j) {
    m.indices.insert(m.indices.end(), {0, at(1, j + 1), at(1, j)});
    m.indices.insert(m.indices.end(), {bottom, at(rings - 1, j), at(rings - 1, j + 1)});
    for (int i = 1; i + 1 < rings; ++i)
      m.indices.insert(m.indices.end(), {at(i, j), at(i, j + 1), at(i + 1, j + 1), at(i, j),
                                         at(i + 1, j + 1), at(i + 1, j)});
  }
  return m;
}

Track Keys(TrackTarget target, int index, Vec3f first, Vec3f last, int frames) {
  Track t;
  t.target = target;
  t.index = index;
  t.keys = {{1, first}, {frames, last}};
  return t;
}

constexpr int kFrames = 8;

// A ground, a mesh that turns, grows and travels, a sphere and a cone that travel together,
// a glass sphere that stays (though it is an animated object, no track moves it), and a
// still sphere.
AnimatedScene MovingScene() {
  AnimatedScene a;
  Scene& s = a.base;
  const MaterialId plain = s.AddMaterial(Material{});
  Material glass;
  glass.transmission = RGB(0.8f, 0.9f, 0.7f);
  const MaterialId clear = s.AddMaterial(glass);
  s.spheres = {{{-2, 1, 2}, 0.8f, plain, false},    // moved with the cone
               {{2.5f, 1, 1}, 0.6f, clear, false},  // an animated object no track moves
               {{0, 3, 6}, 1.0f, plain, false}};    // still
  s.cones = {{{-2, 0, 2}, 0.3f, {-2, 2, 2}, 0.1f, plain, false}};
  TriangleMesh ground;
  ground.material = plain;
  ground.positions = {{-10, 0, -10}, {10, 0, -10}, {10, 0, 10}, {-10, 0, 10}};
  ground.indices = {0, 2, 1, 0, 3, 2};
  s.meshes = {ground, BallMesh({0.5f, 1.2f, 3}, 1.1f, plain)};
  s.lights = {{{-4, 8, -6}, RGB(1)}};
  a.animation.frames = kFrames;
  a.animation.objects = {ObjectSpan{0, 0, 0, 0, 1, 2},  // the ball mesh
                         ObjectSpan{0, 1, 0, 1, 0, 0},  // sphere 0 and the cone
                         ObjectSpan{1, 2, 0, 0, 0, 0}};
  Track turn = Keys(TrackTarget::kRotate, 0, Vec3f(0, 0, 0), Vec3f(300, 0, 0), kFrames);
  turn.axis = Vec3f(0.2f, 1, 0.3f);
  turn.curve = TrackCurve::kCatmullRom;
  a.animation.tracks = {
      turn, Keys(TrackTarget::kScale, 0, Vec3f(1, 0, 0), Vec3f(1.7f, 0, 0), kFrames),
      Keys(TrackTarget::kTranslate, 0, Vec3f(0, 0, 0), Vec3f(0.7f, 0.2f, 1.5f), kFrames),
      Keys(TrackTarget::kTranslate, 1, Vec3f(0, 0, 0), Vec3f(1.5f, 0.5f, -1), kFrames)};
  return a;
}

// A fan of rays from in front of the scene over all of it.
std::vector<Ray> ViewRays() {
  std::vector<Ray> rays;
  const Vec3f eye(0.3f, 2.5f, -7);
  for (int y = 0; y < 72; ++y)
    for (int x = 0; x < 96; ++x) {
      const Vec3f target(-6 + 12.0f * (x + 0.5f) / 96, -1 + 6.0f * (y + 0.5f) / 72, 3);
      rays.push_back(Ray{eye, target - eye});
    }
  return rays;
}

std::vector<Hit> HitsOf(const Accel& accel, const std::vector<Ray>& rays) {
  std::vector<Hit> hits(rays.size());
  for (size_t i = 0; i < rays.size(); i += kPacketSize)
    accel.IntersectPacket(
        &rays[i], static_cast<int>(std::min<size_t>(kPacketSize, rays.size() - i)), &hits[i]);
  return hits;
}

// Rays from each hit towards the light.
std::vector<Ray> ShadowRays(const std::vector<Ray>& rays, const std::vector<Hit>& hits,
                            const Vec3f& light) {
  std::vector<Ray> out;
  for (size_t i = 0; i < rays.size(); ++i) {
    if (!hits[i].valid()) continue;
    const Vec3f p = rays[i].org + rays[i].dir * hits[i].t;
    out.push_back(Ray{p, light - p, 1e-3f, 1 - 1e-3f});
  }
  return out;
}

std::vector<RGB> Transmittances(const Accel& accel, const std::vector<Ray>& rays) {
  std::vector<RGB> out(rays.size());
  for (size_t i = 0; i < rays.size(); i += kPacketSize)
    accel.TransmittancePacket(
        &rays[i], static_cast<int>(std::min<size_t>(kPacketSize, rays.size() - i)), &out[i]);
  return out;
}

bool SameBits(const Hit& a, const Hit& b) {
  return std::memcmp(&a.t, &b.t, sizeof a.t) == 0 && a.object == b.object &&
         a.primitive == b.primitive && a.material == b.material &&
         std::memcmp(&a.u, &b.u, sizeof a.u) == 0 && std::memcmp(&a.v, &b.v, sizeof a.v) == 0 &&
         std::memcmp(&a.geometric_normal, &b.geometric_normal, sizeof(Vec3f)) == 0;
}

TEST(FrameAccels, ModeFollowsWhatMoves) {
  AnimatedScene moving = MovingScene();
  EXPECT_EQ(FrameAccels(moving.base, moving.animation).mode(), FrameAccels::Mode::kInstances);
  EXPECT_EQ(FrameAccels(moving.base, moving.animation, Intersector::kFlat).mode(),
            FrameAccels::Mode::kRebuild);
  // Two objects claiming the same sphere cannot each be an instance of it.
  AnimatedScene overlapping = MovingScene();
  overlapping.animation.objects[2] = ObjectSpan{0, 2, 0, 0, 0, 0};
  overlapping.animation.tracks.push_back(
      Keys(TrackTarget::kScale, 2, Vec3f(1, 0, 0), Vec3f(2, 0, 0), kFrames));
  EXPECT_EQ(FrameAccels(overlapping.base, overlapping.animation).mode(),
            FrameAccels::Mode::kRebuild);
  // Only the camera moves: one structure for every frame.
  AnimatedScene camera = MovingScene();
  camera.animation.tracks = {Keys(TrackTarget::kEye, 0, Vec3f(0, 1, -5), Vec3f(1, 1, -5), kFrames)};
  const FrameAccels shared(camera.base, camera.animation);
  EXPECT_EQ(shared.mode(), FrameAccels::Mode::kShared);
  const Scene f2 = SceneAtFrame(camera.base, camera.animation, 2);
  const Scene f5 = SceneAtFrame(camera.base, camera.animation, 5);
  EXPECT_EQ(shared.ForFrame(f2, 2).get(), shared.ForFrame(f5, 5).get());
}

// Instances trace the frame's transforms applied to the ray rather than to the vertices:
// the two answers differ by float rounding of the coordinates (about 1e-6 of the scene's
// size of ~10), so t agrees to 1e-4 and the normals to a small angle; only rays that pass
// within that distance of an edge or a silhouette may see another primitive.
TEST(FrameAccels, InstancedHitsMatchAPlainBuildOfTheFrame) {
  const AnimatedScene a = MovingScene();
  const FrameAccels accels(a.base, a.animation);
  ASSERT_EQ(accels.mode(), FrameAccels::Mode::kInstances);
  const std::vector<Ray> rays = ViewRays();
  std::vector<uint32_t> first_objects;
  for (int frame = 1; frame <= kFrames; ++frame) {
    SCOPED_TRACE("frame " + std::to_string(frame));
    const Scene scene = SceneAtFrame(a.base, a.animation, frame);
    const Accel plain(scene, Intersector::kEmbree);
    const std::shared_ptr<const Accel> inst = accels.ForFrame(scene, frame);
    const std::vector<Hit> want = HitsOf(plain, rays), got = HitsOf(*inst, rays);
    size_t differ = 0, moving_hits = 0, shifted = 0;
    if (frame == 1)
      for (const Hit& h : want) first_objects.push_back(h.object);
    for (size_t i = 0; i < rays.size(); ++i) {
      if (want[i].object != got[i].object || want[i].primitive != got[i].primitive) {
        ++differ;
        continue;
      }
      if (frame > 1 && first_objects[i] != want[i].object) ++shifted;
      if (!want[i].valid()) continue;
      EXPECT_EQ(got[i].material, want[i].material);
      EXPECT_NEAR(got[i].t, want[i].t, 1e-4f * std::max(1.0f, want[i].t)) << "ray " << i;
      const float cosine =
          Dot(Normalize(got[i].geometric_normal), Normalize(want[i].geometric_normal));
      EXPECT_GT(cosine, 1 - 1e-4f) << "ray " << i;
      const uint32_t o = want[i].object;
      if (o == 0 || o == scene.FirstConeObject() || o == scene.FirstMeshObject() + 1) ++moving_hits;
      if (o == scene.FirstMeshObject() + 1) {
        EXPECT_NEAR(got[i].u, want[i].u, 1e-3f);
        EXPECT_NEAR(got[i].v, want[i].v, 1e-3f);
      }
    }
    EXPECT_LE(differ, rays.size() / 200);
    EXPECT_GT(moving_hits, rays.size() / 20);  // the moving objects are in view
    if (frame == kFrames) {
      EXPECT_GT(shifted, rays.size() / 50);  // and they moved
    }
    // Shadows through the glass sphere and past the moving objects.
    const std::vector<Ray> shadow = ShadowRays(rays, want, scene.lights[0].position);
    const std::vector<RGB> tw = Transmittances(plain, shadow), tg = Transmittances(*inst, shadow);
    size_t shadow_differ = 0, dark = 0;
    for (size_t i = 0; i < shadow.size(); ++i) {
      dark += tw[i].r == 0;
      shadow_differ += std::abs(tw[i].r - tg[i].r) > 1e-5f || std::abs(tw[i].g - tg[i].g) > 1e-5f;
    }
    EXPECT_GT(dark, 0u);
    EXPECT_LE(shadow_differ, shadow.size() / 200);
  }
}

// A frame's structure does not depend on the frames made before it, nor on whether they
// are still alive: frame K after frames 1..K-1 gives the bits of frame K alone.
TEST(FrameAccels, AFrameIsTheSameAfterOtherFramesAsAlone) {
  const AnimatedScene a = MovingScene();
  const std::vector<Ray> rays = ViewRays();
  const int k = 6;
  const FrameAccels sequence(a.base, a.animation);
  std::vector<Scene> scenes;
  scenes.reserve(kFrames);
  std::vector<std::shared_ptr<const Accel>> earlier;
  for (int f = 1; f < k; ++f) {
    scenes.push_back(SceneAtFrame(a.base, a.animation, f));
    earlier.push_back(sequence.ForFrame(scenes.back(), f));
    HitsOf(*earlier.back(), rays);
  }
  const Scene scene = SceneAtFrame(a.base, a.animation, k);
  const std::vector<Hit> after = HitsOf(*sequence.ForFrame(scene, k), rays);
  const FrameAccels alone(a.base, a.animation);
  const std::shared_ptr<const Accel> alone_accel = alone.ForFrame(scene, k);
  const std::vector<Hit> fresh = HitsOf(*alone_accel, rays);
  size_t hits = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    EXPECT_TRUE(SameBits(after[i], fresh[i])) << "ray " << i;
    hits += fresh[i].valid();
  }
  EXPECT_GT(hits, rays.size() / 4);
  const std::vector<Ray> shadow = ShadowRays(rays, fresh, scene.lights[0].position);
  const std::vector<RGB> ta = Transmittances(*sequence.ForFrame(scene, k), shadow);
  const std::vector<RGB> tb = Transmittances(*alone_accel, shadow);
  ASSERT_EQ(ta.size(), tb.size());
  EXPECT_EQ(std::memcmp(ta.data(), tb.data(), ta.size() * sizeof(RGB)), 0);
}

// Frames in flight at once share the built part: their structures, made and traced on
// several threads together, give the bits each gives made alone.
TEST(FrameAccels, FramesMadeOnSeveralThreadsAtOnceAreTheFramesAlone) {
  const AnimatedScene a = MovingScene();
  const FrameAccels accels(a.base, a.animation);
  const std::vector<Ray> rays = ViewRays();
  std::vector<Scene> scenes;
  for (int f = 1; f <= kFrames; ++f) scenes.push_back(SceneAtFrame(a.base, a.animation, f));
  std::vector<std::vector<Hit>> together(kFrames);
  std::vector<std::thread> threads;
  for (int f = 1; f <= kFrames; ++f)
    threads.emplace_back([&, f] {
      const std::shared_ptr<const Accel> accel = accels.ForFrame(scenes[f - 1], f);
      together[f - 1] = HitsOf(*accel, rays);
    });
  for (std::thread& t : threads) t.join();
  for (int f = 1; f <= kFrames; ++f) {
    const FrameAccels alone(a.base, a.animation);
    const std::vector<Hit> want = HitsOf(*alone.ForFrame(scenes[f - 1], f), rays);
    size_t differ = 0;
    for (size_t i = 0; i < rays.size(); ++i) differ += !SameBits(together[f - 1][i], want[i]);
    EXPECT_EQ(differ, 0u) << "frame " << f;
  }
}

// A cut-out quad that turns a quarter about z and moves back: rays pass through its
// transparent texels where they would through the frame's transformed quad, for closest
// hits and shadows alike (the filter sees the ray and the triangle in the same space).
TEST(FrameAccels, CutOutsFollowTheInstance) {
  AnimatedScene a;
  Scene& s = a.base;
  TriangleMesh quad = AddCutOutQuadMaterials(&s);
  TriangleMesh wall = quad;
  for (Vec3f& p : wall.positions) p = Vec3f(p.x * 3, p.y * 3, 6);
  wall.texcoords.clear();
  wall.material = 1;
  s.meshes = {quad, wall};
  a.animation.frames = 2;
  a.animation.objects = {ObjectSpan{0, 0, 0, 0, 0, 1}};
  Track turn = Keys(TrackTarget::kRotate, 0, Vec3f(0, 0, 0), Vec3f(90, 0, 0), 2);
  turn.axis = Vec3f(0, 0, 1);
  a.animation.tracks = {turn, Keys(TrackTarget::kTranslate, 0, Vec3f(0, 0, 0), Vec3f(0, 0, 1), 2)};
  const FrameAccels accels(a.base, a.animation, Intersector::kEmbree);
  ASSERT_EQ(accels.mode(), FrameAccels::Mode::kInstances);
  const Scene scene = SceneAtFrame(a.base, a.animation, 2);
  const Accel plain(scene, Intersector::kEmbree);
  const std::shared_ptr<const Accel> inst = accels.ForFrame(scene, 2);
  int through = 0, stopped = 0;
  for (float x : {-0.5f, 0.5f})
    for (float y : {-0.5f, 0.5f}) {
      const Ray ray{{x, y, 0}, {0, 0, 1}};
      Hit want, got;
      ASSERT_TRUE(plain.Intersect(ray, &want));
      ASSERT_TRUE(inst->Intersect(ray, &got));
      EXPECT_EQ(got.object, want.object) << x << " " << y;
      EXPECT_NEAR(got.t, want.t, 1e-5f);
      through += want.t > 5;
      stopped += want.t < 5;
      const Ray shadow{{x, y, 0}, {0, 0, 1}, 0, 5};
      EXPECT_EQ(inst->Transmittance(shadow), plain.Transmittance(shadow)) << x << " " << y;
    }
  EXPECT_EQ(through, 2);  // the cut-away half, turned to the top
  EXPECT_EQ(stopped, 2);
}

}  // namespace
}  // namespace rowtrace
