// libFuzzer harness: the input is the scene message that rank 0 broadcasts (EncodeScene's
// bytes), as a worker receives it, cut off or corrupted. Decoding it with its hash check
// (DecodeCheckedScene, what the worker runs) must give a scene or a RuntimeFailure: never a
// crash, a sanitizer report, memory out of proportion to the message, or a hang.
//
// Past the hash check the worker trusts the scene as rank 0 validated it. The harness goes
// on as if any message that decodes had passed it: the scene must survive another round
// trip, Validate must accept it or throw InputError, and an accepted scene's textures and
// texture coordinates must sample without fault.
//
// The mutator works in two modes, half the time each: libFuzzer's own, on the bytes (a
// message cut off, a count or a bit changed), and a structured one that decodes the
// message, changes a field of the scene (a texture's size, an index, a count, a float, a
// bool's byte) and encodes it again under its new hash, so that the change gets past the
// hash check. ROWTRACE_FUZZ_WIRE=bytes keeps to the first.
//
// Seeds: ROWTRACE_FUZZ_WIRE_SEEDS=DIR writes the messages of a few scenes there and exits
// (fuzz/seeds/scene_wire holds them).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <string_view>

#include "cluster/scene_hash.h"
#include "core/error.h"
#include "scene/builtin_scenes.h"
#include "scene/load_scene.h"
#include "scene/scene_files.h"
#include "scene/scene_wire.h"

extern "C" size_t LLVMFuzzerMutate(uint8_t* data, size_t size, size_t max_size);

namespace {

using namespace rowtrace;

[[noreturn]] void Fail(const char* what) {
  std::fprintf(stderr, "fuzz_scene_wire: %s\n", what);
  std::abort();
}

// whitted with a 2x2 texture as an image pigment, a colour map and a cut-out, on a mesh
// with texture coordinates, vertex colours and per-triangle materials.
Scene TexturedScene() {
  Scene s = MakeWhittedScene();
  Texture t;
  t.name = "checker.png";
  t.width = t.height = 2;
  t.rgba = {255, 0, 0, 255, 0, 255, 0, 0, 0, 0, 255, 0, 255, 255, 255, 255};
  s.textures.push_back(t);
  t.name = "grey.png";
  t.width = 1;
  t.grey_alpha = true;
  t.rgba = {0, 0, 0, 255, 200, 200, 200, 255};
  s.textures.push_back(t);
  Material cut;
  cut.name = "cut";
  cut.texture = 0;
  cut.cutout = 1;
  const MaterialId cut_id = s.AddMaterial(cut);
  s.materials.at(0).pigment.image = 0;
  s.materials.at(0).pigment.image_from_world = {0.5f, 0.25f, 0, 0.1f, -0.25f, 0.5f, 0, 0};
  TriangleMesh m;
  m.name = "wedge";
  m.positions = {Vec3f(-1, 0, 2), Vec3f(1, 0, 2), Vec3f(0, 1.5f, 2.5f), Vec3f(0, -1, 3)};
  m.normals = {Vec3f(0, 0, -1), Vec3f(0, 0, -1), Vec3f(0, 0.6f, -0.8f), Vec3f(0, -0.6f, -0.8f)};
  m.indices = {0, 1, 2, 0, 3, 1};
  m.face_materials = {cut_id, 0};
  m.texcoords = {{0, 0}, {3, 0}, {0, 3}, {3, 3}};
  m.colors = {RGB(1, 0, 0), RGB(0, 1, 0), RGB(0, 0, 1), RGB(1)};
  s.meshes.push_back(m);
  return s;
}

void WriteSeeds(const std::string& dir) {
  std::vector<std::pair<std::string, Scene>> scenes;
  scenes.emplace_back("whitted", MakeWhittedScene());
  scenes.emplace_back("orbit", MakeOrbitScene());
  scenes.emplace_back("textured", TexturedScene());
  for (const char* path : {"scenes/spd/balls-2.nff", "scenes/examples/cylinders.json",
                           "scenes/examples/pyramids.json"}) {
    SceneFiles files;
    Scene s = LoadScene(std::string(ROWTRACE_SOURCE_DIR) + "/" + path, files);
    std::string name = path;
    name = name.substr(name.rfind('/') + 1);
    scenes.emplace_back(name.substr(0, name.rfind('.')), std::move(s));
  }
  for (const auto& [name, scene] : scenes) {
    scene.Validate();
    const std::string bytes = EncodeScene(scene, HashScene(scene));
    std::ofstream(dir + "/" + name + ".bin", std::ios::binary) << bytes;
    std::printf("%s/%s.bin: %zu bytes\n", dir.c_str(), name.c_str(), bytes.size());
  }
}

bool BytesOnly() {
  static const bool bytes_only = [] {
    const char* mode = std::getenv("ROWTRACE_FUZZ_WIRE");
    return mode && std::string(mode) == "bytes";
  }();
  return bytes_only;
}

// A float that tests a check: non-finite, beyond the coordinate range, tiny, or negative.
float OddFloat(std::minstd_rand& rng) {
  const float values[] = {std::numeric_limits<float>::quiet_NaN(),
                          std::numeric_limits<float>::infinity(),
                          -std::numeric_limits<float>::infinity(),
                          std::numeric_limits<float>::max(),
                          std::numeric_limits<float>::denorm_min(),
                          2e12f,
                          -1,
                          0,
                          -0.0f,
                          1e-30f};
  return values[rng() % (sizeof values / sizeof values[0])];
}

int32_t OddInt(std::minstd_rand& rng, int64_t n) {
  const int64_t values[] = {-2, -1, 0, 1, n - 1, n, n + 1, INT32_MAX, INT32_MIN, 65536};
  return static_cast<int32_t>(values[rng() % (sizeof values / sizeof values[0])]);
}

template <typename T>
T& Pick(std::vector<T>& v, std::minstd_rand& rng) {
  return v[rng() % v.size()];
}

template <typename T>
void Resize(std::vector<T>& v, std::minstd_rand& rng) {
  const size_t sizes[] = {0, v.size() > 0 ? v.size() - 1 : 0, v.size() + 1, v.size() * 2};
  v.resize(sizes[rng() % 4]);
}

// One change to one field of `s`.
void MutateScene(Scene& s, std::minstd_rand& rng) {
  switch (rng() % 12) {
    case 0:
      if (!s.textures.empty()) {
        Texture& t = Pick(s.textures, rng);
        (rng() % 2 ? t.width : t.height) = OddInt(rng, rng() % 2 ? t.width : t.height);
      }
      break;
    case 1:
      if (!s.textures.empty()) Resize(Pick(s.textures, rng).rgba, rng);
      break;
    case 2:
      if (!s.materials.empty()) {
        Material& m = Pick(s.materials, rng);
        const int32_t id = OddInt(rng, static_cast<int64_t>(s.textures.size()));
        (rng() % 3 == 0 ? m.texture : rng() % 2 ? m.cutout : m.pigment.image) = id;
      }
      break;
    case 3: {
      const uint32_t id =
          static_cast<uint32_t>(OddInt(rng, static_cast<int64_t>(s.materials.size())));
      if (!s.spheres.empty() && rng() % 3 == 0)
        Pick(s.spheres, rng).material = id;
      else if (!s.cones.empty() && rng() % 2)
        Pick(s.cones, rng).material = id;
      else if (!s.meshes.empty()) {
        TriangleMesh& m = Pick(s.meshes, rng);
        if (!m.face_materials.empty() && rng() % 2)
          Pick(m.face_materials, rng) = id;
        else
          m.material = id;
      }
      break;
    }
    case 4:
      if (!s.meshes.empty()) {
        TriangleMesh& m = Pick(s.meshes, rng);
        if (!m.indices.empty())
          Pick(m.indices, rng) =
              static_cast<uint32_t>(OddInt(rng, static_cast<int64_t>(m.positions.size())));
      }
      break;
    case 5:
      if (!s.meshes.empty()) {
        TriangleMesh& m = Pick(s.meshes, rng);
        switch (rng() % 6) {
          case 0:
            Resize(m.positions, rng);
            break;
          case 1:
            Resize(m.normals, rng);
            break;
          case 2:
            Resize(m.indices, rng);
            break;
          case 3:
            Resize(m.face_materials, rng);
            break;
          case 4:
            Resize(m.colors, rng);
            break;
          default:
            Resize(m.texcoords, rng);
            break;
        }
      }
      break;
    case 6: {
      const float f = OddFloat(rng);
      switch (rng() % 6) {
        case 0:
          s.camera.eye.x = f;
          break;
        case 1:
          s.camera.fov_degrees = f;
          break;
        case 2:
          if (!s.spheres.empty()) Pick(s.spheres, rng).radius = f;
          break;
        case 3:
          if (!s.cones.empty()) Pick(s.cones, rng).apex_radius = f;
          break;
        case 4:
          if (!s.lights.empty()) Pick(s.lights, rng).position.y = f;
          break;
        default:
          if (!s.meshes.empty()) {
            TriangleMesh& m = Pick(s.meshes, rng);
            if (!m.texcoords.empty())
              Pick(m.texcoords, rng).u = f;
            else if (!m.positions.empty())
              Pick(m.positions, rng).z = f;
          }
      }
      break;
    }
    case 7:
      if (!s.materials.empty()) {
        Material& m = Pick(s.materials, rng);
        if (rng() % 2)
          m.ior = OddFloat(rng);
        else
          m.pigment.image_from_world[rng() % 8] = OddFloat(rng);
      }
      break;
    case 8:  // one more or one fewer of something
      switch (rng() % 5) {
        case 0:
          if (!s.materials.empty()) s.materials.pop_back();
          break;
        case 1:
          if (!s.textures.empty())
            s.textures.pop_back();
          else
            s.textures.emplace_back();
          break;
        case 2:
          if (!s.meshes.empty()) s.meshes.push_back(Pick(s.meshes, rng));
          break;
        case 3:
          s.spheres.emplace_back();
          break;
        default:
          s.cones.emplace_back();
          break;
      }
      break;
    case 9: {
      const int32_t v = OddInt(rng, 600);
      (rng() % 3 == 0 ? s.width : rng() % 2 ? s.height : s.max_depth) = v;
      break;
    }
    case 10:
      if (!s.meshes.empty())
        Pick(s.meshes, rng).name.assign(rng() % 300, '\xff');
      else
        s.name.assign(rng() % 300, '\0');
      break;
    default:
      if (!s.textures.empty()) Pick(s.textures, rng).grey_alpha ^= true;
      break;
  }
}

// Decodes `bytes`, changes one field and encodes the result under its new hash, mostly; or
// under the old one. Empty if the bytes do not decode.
std::string MutateMessage(std::string_view bytes, std::minstd_rand& rng) {
  Scene s;
  uint64_t sent = 0;
  try {
    s = DecodeScene(bytes, &sent);
  } catch (const RuntimeFailure&) {
    return {};
  }
  MutateScene(s, rng);
  std::string out = EncodeScene(s, rng() % 8 ? HashScene(s) : sent);
  if (rng() % 8 == 0) {
    // A bool of the camera as a byte no bool holds, after the hash was taken.
    const size_t at =
        8 + 8 + 4 + s.name.size() +
        (rng() % 2 ? offsetof(Camera, left_handed) : offsetof(Camera, fov_between_pixel_centres));
    if (at < out.size()) out[at] = static_cast<char>(2 + rng() % 254);
  }
  return out;
}

void Sample(const Scene& s) {
  const float coords[] = {0, 0.5f, 1, -1e-7f, 1e30f, -std::numeric_limits<float>::infinity()};
  for (const Texture& t : s.textures)
    for (float u : coords)
      for (float v : coords) {
        const RGB c = t.ColorAt(u, v);
        const float a = t.AlphaAt(u, v);
        if (!c.IsFinite() || !std::isfinite(a)) Fail("a texture sampled to a non-finite value");
      }
  // What the renderer asks of every mesh triangle a ray hits.
  const Vec3f org(0.1f, 0.2f, -5), dir(0, 0, 1);
  for (const TriangleMesh& m : s.meshes)
    for (uint32_t i = 0; i < m.TriangleCount(); ++i) {
      if (m.MaterialOf(i) >= s.materials.size()) Fail("Validate let a material id through");
      CutAway(s, m, i, org, dir);
      if (!m.texcoords.empty()) TexCoordOnRay(m, i, org, dir);
    }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (const char* dir = std::getenv("ROWTRACE_FUZZ_WIRE_SEEDS")) {
    WriteSeeds(dir);
    std::exit(0);
  }
  return 0;
}

extern "C" size_t LLVMFuzzerCustomMutator(uint8_t* data, size_t size, size_t max_size,
                                          unsigned int seed) {
  std::minstd_rand rng(seed);
  if (!BytesOnly() && rng() % 2) {
    const std::string out =
        MutateMessage(std::string_view(reinterpret_cast<const char*>(data), size), rng);
    if (!out.empty() && out.size() <= max_size) {
      std::memcpy(data, out.data(), out.size());
      return out.size();
    }
  }
  return LLVMFuzzerMutate(data, size, max_size);
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  uint64_t hash = 0;
  bool accepted = false;
  try {
    DecodeCheckedScene(bytes, &hash);
    accepted = true;
  } catch (const RuntimeFailure&) {
  }
  Scene s;
  uint64_t sent = 0;
  try {
    s = DecodeScene(bytes, &sent);
  } catch (const RuntimeFailure&) {
    if (accepted) Fail("DecodeScene refused what DecodeCheckedScene accepted");
    return 0;
  }
  const uint64_t got = HashScene(s);
  if (accepted != (got == sent)) Fail("the hash check disagrees with the hash");
  // Encoded again under its own hash, the scene decodes and passes the check.
  uint64_t again = 0;
  const Scene round = DecodeCheckedScene(EncodeScene(s, got), &again);
  if (again != got || HashScene(round) != got) Fail("a decoded scene does not round-trip");
  try {
    s.Validate();
  } catch (const InputError&) {
    return 0;
  }
  Sample(s);
  return 0;
}
