#include "scene/scene_wire.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <cstring>
#include <string>

#include "accel/accel.h"
#include "cluster/frame.h"
#include "cluster/scene_hash.h"
#include "core/error.h"
#include "interp/interpolator.h"
#include "render/renderer.h"
#include "scene/animation.h"
#include "scene/builtin_scenes.h"
#include "scene/load_scene.h"
#include "scene/scene_fields.h"

namespace rowtrace {
namespace {

std::vector<RGB> Render(const Scene& scene) {
  const Accel accel(scene);
  RenderSettings rs;
  rs.width = 48;
  rs.height = 32;
  rs.samples_per_pixel = 4;
  rs.max_depth = scene.max_depth;
  const Renderer renderer(scene, accel, rs);
  const Interpolator bands(renderer, InterpSettings{});
  RunOptions run;
  run.progress = false;
  const Image image = RenderFrameLocal(bands, run, 1).pixels.linear;
  return image.pixels();
}

// Every kind of object and field: spheres (one inside-only), cones, a smooth mesh with
// per-triangle materials, checkers, glass, lights.
std::vector<Scene> Scenes() {
  std::vector<Scene> scenes;
  scenes.push_back(*MakeBuiltinScene("whitted"));
  SceneFiles files;
  scenes.push_back(LoadScene(std::string(ROWTRACE_SOURCE_DIR) + "/scenes/spd/teapot-3.nff", files));
  Scene mesh = *MakeBuiltinScene("whitted");
  TriangleMesh m;
  m.name = "wedge";
  m.positions = {Vec3f(-1, 0, 2), Vec3f(1, 0, 2), Vec3f(0, 1.5f, 2.5f), Vec3f(0, -1, 3)};
  m.normals = {Vec3f(0, 0, -1), Vec3f(0, 0, -1), Vec3f(0, 0.6f, -0.8f), Vec3f(0, -0.6f, -0.8f)};
  m.indices = {0, 1, 2, 0, 3, 1};
  m.face_materials = {0, static_cast<MaterialId>(mesh.materials.size() - 1)};
  mesh.meshes.push_back(m);
  mesh.spheres.at(0).inside_only = true;
  scenes.push_back(mesh);
  // Textures (a colour and a cut-out), texture coordinates and vertex colours.
  Scene textured = *MakeBuiltinScene("whitted");
  Texture checker;
  checker.name = "checker.png";
  checker.width = checker.height = 2;
  checker.rgba = {255, 0, 0, 255, 0, 255, 0, 0, 0, 0, 255, 0, 255, 255, 255, 255};
  textured.textures.push_back(checker);
  Material cut;
  cut.texture = 0;
  cut.cutout = 0;
  textured.AddMaterial(cut);
  textured.materials.at(0).pigment.image = 0;  // an image pigment, turned and scaled
  textured.materials.at(0).pigment.image_from_world = {0.5f, 0.25f, 0, 0.1f, -0.25f, 0.5f, 0, 0};
  m.face_materials = {static_cast<MaterialId>(textured.materials.size() - 1), 0};
  m.texcoords = {{0, 0}, {3, 0}, {0, 3}, {3, 3}};
  m.colors = {RGB(1, 0, 0), RGB(0, 1, 0), RGB(0, 0, 1), RGB(1)};
  textured.meshes.push_back(m);
  scenes.push_back(textured);
  return scenes;
}

TEST(SceneWire, RoundTripsToTheSameHashAndImage) {
  for (const Scene& scene : Scenes()) {
    const uint64_t hash = HashScene(scene);
    uint64_t got_hash = 0;
    const Scene decoded = DecodeCheckedScene(EncodeScene(scene, hash), &got_hash);
    EXPECT_EQ(got_hash, hash) << scene.name;
    EXPECT_EQ(decoded.materials.size(), scene.materials.size());
    EXPECT_EQ(decoded.TriangleCount(), scene.TriangleCount());
    EXPECT_EQ(Render(decoded), Render(scene)) << scene.name;
  }
}

std::string ErrorOf(const std::string& bytes) {
  try {
    uint64_t hash = 0;
    DecodeCheckedScene(bytes, &hash);
  } catch (const RuntimeFailure& e) {
    return e.what();
  }
  return "no error";
}

TEST(SceneWire, RefusesAChangedScene) {
  const Scene scene = Scenes()[1];  // teapot-3: its mesh is most of the bytes
  const std::string bytes = EncodeScene(scene, HashScene(scene));
  // One bit of one vertex, two thirds in: the bytes still decode, to another scene.
  std::string flipped = bytes;
  flipped[flipped.size() * 2 / 3] ^= 0x10;
  EXPECT_NE(ErrorOf(flipped).find("fails its hash check"), std::string::npos) << ErrorOf(flipped);
  // The right scene under another hash is refused too.
  const std::string other_hash = EncodeScene(scene, HashScene(scene) ^ 1);
  EXPECT_NE(ErrorOf(other_hash).find("fails its hash check"), std::string::npos);
}

TEST(SceneWire, RefusesMalformedBytes) {
  const Scene scene = Scenes()[0];
  const std::string bytes = EncodeScene(scene, HashScene(scene));
  EXPECT_NE(ErrorOf(bytes.substr(0, bytes.size() - 1)).find("malformed scene message"),
            std::string::npos);
  EXPECT_NE(ErrorOf(bytes + "x").find("malformed scene message"), std::string::npos);
  EXPECT_NE(ErrorOf("RTSCENE0" + bytes.substr(8)).find("not a scene"), std::string::npos);
  EXPECT_NE(ErrorOf("").find("not a scene"), std::string::npos);
  // A count far beyond the message's size is refused before anything is allocated for it.
  std::string huge = bytes;
  const uint64_t count = ~uint64_t{0} / 2;
  std::memcpy(huge.data() + 8 + 8, &count, sizeof count);  // the scene name's length
  EXPECT_NE(ErrorOf(huge).find("malformed scene message"), std::string::npos);
}

// A bool's byte other than 0 or 1 is malformed, refused before the hash check reads it: what
// any code makes of such a bool is undefined (found by fuzz/fuzz_scene_wire).
TEST(SceneWire, RefusesABoolThatIsNeitherZeroNorOne) {
  const Scene scene = Scenes()[2];  // its sphere 0 is inside-only
  ASSERT_TRUE(scene.spheres.at(0).inside_only);
  const std::string bytes = EncodeScene(scene, HashScene(scene));
  std::string camera = bytes;
  camera.at(8 + 8 + 4 + scene.name.size() + offsetof(Camera, left_handed)) = 3;
  EXPECT_NE(ErrorOf(camera).find("malformed scene message"), std::string::npos) << ErrorOf(camera);
  const size_t at =
      bytes.find(std::string(reinterpret_cast<const char*>(&scene.spheres[0]), sizeof(Sphere)));
  ASSERT_NE(at, std::string::npos);
  std::string sphere = bytes;
  sphere[at + offsetof(Sphere, inside_only)] = 2;
  EXPECT_NE(ErrorOf(sphere).find("malformed scene message"), std::string::npos) << ErrorOf(sphere);
  Scene coned = Scenes()[1];  // teapot-3 has no cones: one inside-only cone, then a byte 2
  Cone cone;
  cone.apex = Vec3f(0, 1, 0);
  cone.inside_only = true;
  coned.cones.push_back(cone);
  std::string cones = EncodeScene(coned, HashScene(coned));
  const size_t cone_at =
      cones.find(std::string(reinterpret_cast<const char*>(&coned.cones[0]), sizeof(Cone)));
  ASSERT_NE(cone_at, std::string::npos);
  uint64_t hash = 0;
  EXPECT_NO_THROW(DecodeCheckedScene(cones, &hash));
  cones[cone_at + offsetof(Cone, inside_only)] = 2;
  EXPECT_NE(ErrorOf(cones).find("malformed scene message"), std::string::npos) << ErrorOf(cones);
}

// A frame's hash covers what the animation sets at that frame, without the scene's vertices.
TEST(SceneHash, FrameHashTellsApartWhatTheAnimationSets) {
  const Scene base = MakeOrbitScene();
  const Animation animation = MakeOrbitAnimation();
  const uint64_t sequence = HashScene(base);
  auto hash_of = [&](int frame) {
    return HashFrame(sequence, frame, SceneAtFrame(base, animation, frame),
                     ObjectTransformsAtFrame(animation, frame));
  };
  EXPECT_EQ(hash_of(7), hash_of(7));
  EXPECT_NE(hash_of(7), hash_of(8));
  const Scene frame = SceneAtFrame(base, animation, 7);
  const std::vector<Transform> moves = ObjectTransformsAtFrame(animation, 7);
  ASSERT_FALSE(moves.empty());
  const uint64_t h = HashFrame(sequence, 7, frame, moves);
  EXPECT_NE(HashFrame(sequence ^ 1, 7, frame, moves), h);  // another scene or animation
  Scene moved_camera = frame;
  moved_camera.camera.eye.x = std::nextafter(moved_camera.camera.eye.x, 1e9f);
  EXPECT_NE(HashFrame(sequence, 7, moved_camera, moves), h);
  Scene moved_light = frame;
  moved_light.lights.at(0).position.y += 0.5f;
  EXPECT_NE(HashFrame(sequence, 7, moved_light, moves), h);
  std::vector<Transform> nudged = moves;
  nudged[0].m[1][3] = std::nextafter(nudged[0].m[1][3], 1e9);
  EXPECT_NE(HashFrame(sequence, 7, frame, nudged), h);
}

}  // namespace
}  // namespace rowtrace

namespace rowtrace {
namespace {

// Changes the k-th leaf field that Fields reaches (counting the first element of each
// vector), and counts the leaves.
class ChangeOneField {
 public:
  explicit ChangeOneField(int k) : k_(k) {}
  template <typename T>
  void Field(const char* name, T& x) {
    const std::string at = path_;
    path_ += std::string(".") + name;
    Visit(x);
    path_ = at;
  }
  int leaves() const { return leaves_; }
  const std::string& changed() const { return changed_; }

 private:
  template <typename T>
  void Visit(T& x) {
    if constexpr (IsVector<T>::value) {
      if (!x.empty()) Visit(x[0]);
    } else if constexpr (IsOptional<T>::value) {
      if (Leaf()) x = x ? std::nullopt : std::optional(typename T::value_type{});
      if (x) Visit(*x);
    } else if constexpr (HasFields<T>) {
      Fields(*this, x);
    } else if (Leaf()) {
      if constexpr (std::is_same_v<T, std::string>) {
        x += "+";
      } else if constexpr (std::is_same_v<T, bool>) {
        x = !x;
      } else if constexpr (std::is_same_v<T, Vec3f>) {
        x.x += 0.5f;
      } else if constexpr (std::is_same_v<T, RGB>) {
        x.g += 0.25f;
      } else if constexpr (std::is_enum_v<T>) {
        for (const auto& [value, name] : EnumNames<T>::kTable)
          if (value != x) {
            x = value;
            break;
          }
      } else if constexpr (std::is_floating_point_v<T>) {
        x = x * 2 + 1;  // + 1 alone is lost on a large default (1e30)
      } else if constexpr (std::is_arithmetic_v<T>) {
        x = static_cast<T>(x + 1);
      } else {
        x[0] += 1;  // std::array
      }
    }
  }
  bool Leaf() {
    if (leaves_++ != k_) return false;
    changed_ = path_;
    return true;
  }
  int k_, leaves_ = 0;
  std::string path_, changed_;
};

// Fields is the one list of the scene's fields: each one changed alone changes the hash,
// and arrives changed through the wire. A field left out of Fields fails the size checks
// in scene_fields.h; one listed there but lost by the wire or the hash fails here.
TEST(SceneFields, EveryFieldTravelsAndIsHashed) {
  Scene full = Scenes()[3];  // textures, texture coordinates and vertex colours
  full.cones.push_back(Cone{Vec3f(0, 0, 0), 1, Vec3f(0, 1, 0), 0.5f, 0, false});
  full.materials.at(0).pigment.checker_other = RGB(0.5f);
  full.meshes.at(0).face_materials.assign(full.meshes.at(0).TriangleCount(), 0);
  full.discs.push_back(Disc{Vec3f(0, -1, 4), Vec3f(0, 1, 0), 0.5f, 2, 0});
  full.boxes.push_back(Box{Vec3f(-1, -1, 5), Vec3f(1, 1, 6), 0});
  full.clip_planes.push_back(ClipPlane{Vec3f(1, 0, 0), 0.5f});
  full.clip_ranges.push_back(ClipRange{0, 1, 0, 1});
  ChangeOneField count(-1);
  Fields(count, full);
  ASSERT_GT(count.leaves(), 50);
  const uint64_t base = HashScene(full);
  for (int k = 0; k < count.leaves(); ++k) {
    Scene changed = full;
    ChangeOneField change(k);
    Fields(change, changed);
    const uint64_t hash = HashScene(changed);
    EXPECT_NE(hash, base) << change.changed() << " is not hashed";
    uint64_t sent = 0;
    const Scene received = DecodeScene(EncodeScene(changed, hash), &sent);
    EXPECT_EQ(HashScene(received), hash) << change.changed() << " does not travel";
  }
}

}  // namespace
}  // namespace rowtrace
