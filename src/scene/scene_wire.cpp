#include "scene/scene_wire.h"

#include <array>
#include <cstddef>
#include <cstring>
#include <type_traits>

#include "core/error.h"
#include "core/wire_bytes.h"

namespace rowtrace {

namespace {

constexpr char kMagic[8] = {'R', 'T', 'S', 'C', 'E', 'N', 'E', '1'};

// Fixed-size fields go as they are; the parts with strings, optionals and arrays field by
// field.
struct MaterialFields {
  RGB color, checker_other, reflection, transmission;
  float cell, ambient, diffuse, specular, shininess, ior;
  uint8_t has_checker, fresnel;
};

void PutMaterial(WireWriter& w, const Material& m) {
  w.PutString(m.name);
  MaterialFields f{m.pigment.color,
                   m.pigment.checker_other.value_or(RGB(0)),
                   m.reflection,
                   m.transmission,
                   m.pigment.cell,
                   m.ambient,
                   m.diffuse,
                   m.specular,
                   m.shininess,
                   m.ior,
                   static_cast<uint8_t>(m.pigment.checker_other.has_value()),
                   static_cast<uint8_t>(m.fresnel)};
  w.Put(f);
  w.Put(std::array<int32_t, 2>{m.texture, m.cutout});
  w.Put(m.pigment.image);
  w.Put(m.pigment.image_from_world);
}

Material GetMaterial(WireReader& r) {
  Material m;
  m.name = r.GetString();
  const auto f = r.Get<MaterialFields>();
  m.pigment.color = f.color;
  if (f.has_checker) m.pigment.checker_other = f.checker_other;
  m.pigment.cell = f.cell;
  m.ambient = f.ambient;
  m.diffuse = f.diffuse;
  m.specular = f.specular;
  m.shininess = f.shininess;
  m.reflection = f.reflection;
  m.transmission = f.transmission;
  m.ior = f.ior;
  m.fresnel = f.fresnel != 0;
  const auto textures = r.Get<std::array<int32_t, 2>>();
  m.texture = textures[0];
  m.cutout = textures[1];
  m.pigment.image = r.Get<int32_t>();
  m.pigment.image_from_world = r.Get<std::array<float, 8>>();
  return m;
}

void PutMesh(WireWriter& w, const TriangleMesh& m) {
  w.PutString(m.name);
  w.PutArray(m.positions);
  w.PutArray(m.normals);
  w.PutArray(m.indices);
  w.Put(m.material);
  w.PutArray(m.face_materials);
  w.PutArray(m.colors);
  w.PutArray(m.texcoords);
}

TriangleMesh GetMesh(WireReader& r) {
  TriangleMesh m;
  m.name = r.GetString();
  m.positions = r.GetArray<Vec3f>();
  m.normals = r.GetArray<Vec3f>();
  m.indices = r.GetArray<uint32_t>();
  m.material = r.Get<MaterialId>();
  m.face_materials = r.GetArray<MaterialId>();
  m.colors = r.GetArray<RGB>();
  m.texcoords = r.GetArray<TexCoord>();
  return m;
}

// A bool travels as its byte in memory. Any byte but 0 or 1 is no bool: a read of it, by
// the hash check first, is undefined.
template <typename T>
bool IsBool(const T& v, size_t offset) {
  static_assert(std::is_standard_layout_v<T>);
  uint8_t byte;
  std::memcpy(&byte, reinterpret_cast<const char*>(&v) + offset, 1);
  return byte <= 1;
}

}  // namespace

std::string EncodeScene(const Scene& s, uint64_t hash) {
  static_assert(std::is_trivially_copyable_v<Camera> && std::is_trivially_copyable_v<PointLight> &&
                std::is_trivially_copyable_v<Sphere> && std::is_trivially_copyable_v<Cone>);
  std::string out(kMagic, sizeof kMagic);
  WireWriter w(&out);
  w.Put(hash);
  w.PutString(s.name);
  w.Put(s.camera);
  w.Put(s.background);
  w.Put(s.ambient);
  w.PutArray(s.lights);
  w.Put(static_cast<uint64_t>(s.materials.size()));
  for (const Material& m : s.materials) PutMaterial(w, m);
  w.PutArray(s.spheres);
  w.PutArray(s.cones);
  w.Put(static_cast<uint64_t>(s.meshes.size()));
  for (const TriangleMesh& m : s.meshes) PutMesh(w, m);
  w.Put(std::array<int32_t, 3>{s.width, s.height, s.max_depth});
  w.Put(static_cast<uint64_t>(s.textures.size()));
  for (const Texture& t : s.textures) {
    w.PutString(t.name);
    w.Put(std::array<int32_t, 3>{t.width, t.height, t.grey_alpha ? 1 : 0});
    w.PutArray(t.rgba);
  }
  return out;
}

Scene DecodeScene(std::string_view bytes, uint64_t* hash) {
  if (bytes.size() < sizeof kMagic || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    throw RuntimeFailure("malformed scene message (" + std::to_string(bytes.size()) +
                         " bytes): not a scene");
  WireReader r(bytes.substr(sizeof kMagic), "scene");
  Scene s;
  *hash = r.Get<uint64_t>();
  s.name = r.GetString();
  s.camera = r.Get<Camera>();
  r.Check(IsBool(s.camera, offsetof(Camera, fov_between_pixel_centres)) &&
          IsBool(s.camera, offsetof(Camera, left_handed)));
  s.background = r.Get<RGB>();
  s.ambient = r.Get<RGB>();
  s.lights = r.GetArray<PointLight>();
  const uint64_t materials = r.Get<uint64_t>();
  for (uint64_t i = 0; i < materials; ++i) s.materials.push_back(GetMaterial(r));
  s.spheres = r.GetArray<Sphere>();
  for (const Sphere& sphere : s.spheres) r.Check(IsBool(sphere, offsetof(Sphere, inside_only)));
  s.cones = r.GetArray<Cone>();
  for (const Cone& cone : s.cones) r.Check(IsBool(cone, offsetof(Cone, inside_only)));
  const uint64_t meshes = r.Get<uint64_t>();
  for (uint64_t i = 0; i < meshes; ++i) s.meshes.push_back(GetMesh(r));
  const auto sizes = r.Get<std::array<int32_t, 3>>();
  s.width = sizes[0];
  s.height = sizes[1];
  s.max_depth = sizes[2];
  const uint64_t textures = r.Get<uint64_t>();
  for (uint64_t i = 0; i < textures; ++i) {
    Texture t;
    t.name = r.GetString();
    const auto dims = r.Get<std::array<int32_t, 3>>();
    t.width = dims[0];
    t.height = dims[1];
    t.grey_alpha = dims[2] != 0;
    t.rgba = r.GetArray<uint8_t>();
    s.textures.push_back(std::move(t));
  }
  r.End();
  return s;
}

}  // namespace rowtrace
