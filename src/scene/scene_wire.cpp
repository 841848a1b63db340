#include "scene/scene_wire.h"

#include <array>
#include <cstring>
#include <type_traits>

#include "core/error.h"

namespace rowtrace {

namespace {

constexpr char kMagic[8] = {'R', 'T', 'S', 'C', 'E', 'N', 'E', '1'};

class Writer {
 public:
  template <typename T>
  void Put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void String(const std::string& s) { Array(s.data(), s.size()); }
  template <typename T>
  void Array(const std::vector<T>& v) {
    Array(v.data(), v.size());
  }
  template <typename T>
  void Array(const T* data, size_t n) {
    static_assert(std::is_trivially_copyable_v<T>);
    Put(static_cast<uint64_t>(n));
    out_.append(reinterpret_cast<const char*>(data), n * sizeof(T));
  }
  std::string& out() { return out_; }

 private:
  std::string out_;
};

class Reader {
 public:
  explicit Reader(std::string_view bytes) : bytes_(bytes) {}
  template <typename T>
  T Get() {
    static_assert(std::is_trivially_copyable_v<T>);
    T v;
    std::memcpy(&v, Take(sizeof v), sizeof v);
    return v;
  }
  std::string String() {
    const uint64_t n = Count(1);
    return std::string(Take(n), n);
  }
  template <typename T>
  std::vector<T> Array() {
    const uint64_t n = Count(sizeof(T));
    std::vector<T> v(n);
    if (n > 0) std::memcpy(v.data(), Take(n * sizeof(T)), n * sizeof(T));
    return v;
  }
  void End() const {
    if (at_ != bytes_.size()) Fail();
  }

 private:
  // A count of items of `size` bytes that the rest of the message can hold.
  uint64_t Count(size_t size) {
    const uint64_t n = Get<uint64_t>();
    if (n > (bytes_.size() - at_) / size) Fail();
    return n;
  }
  const char* Take(size_t n) {
    if (bytes_.size() - at_ < n) Fail();
    const char* p = bytes_.data() + at_;
    at_ += n;
    return p;
  }
  [[noreturn]] void Fail() const {
    throw RuntimeFailure("malformed scene message (" + std::to_string(bytes_.size()) + " bytes)");
  }
  std::string_view bytes_;
  size_t at_ = 0;
};

// Fixed-size fields go as they are; the parts with strings, optionals and arrays field by
// field.
struct MaterialFields {
  RGB color, checker_other, reflection, transmission;
  float cell, ambient, diffuse, specular, shininess, ior;
  uint8_t has_checker, fresnel;
};

void PutMaterial(Writer& w, const Material& m) {
  w.String(m.name);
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
}

Material GetMaterial(Reader& r) {
  Material m;
  m.name = r.String();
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
  return m;
}

void PutMesh(Writer& w, const TriangleMesh& m) {
  w.String(m.name);
  w.Array(m.positions);
  w.Array(m.normals);
  w.Array(m.indices);
  w.Put(m.material);
  w.Array(m.face_materials);
}

TriangleMesh GetMesh(Reader& r) {
  TriangleMesh m;
  m.name = r.String();
  m.positions = r.Array<Vec3f>();
  m.normals = r.Array<Vec3f>();
  m.indices = r.Array<uint32_t>();
  m.material = r.Get<MaterialId>();
  m.face_materials = r.Array<MaterialId>();
  return m;
}

}  // namespace

std::string EncodeScene(const Scene& s, uint64_t hash) {
  static_assert(std::is_trivially_copyable_v<Camera> && std::is_trivially_copyable_v<PointLight> &&
                std::is_trivially_copyable_v<Sphere> && std::is_trivially_copyable_v<Cone>);
  Writer w;
  w.out().append(kMagic, sizeof kMagic);
  w.Put(hash);
  w.String(s.name);
  w.Put(s.camera);
  w.Put(s.background);
  w.Put(s.ambient);
  w.Array(s.lights);
  w.Put(static_cast<uint64_t>(s.materials.size()));
  for (const Material& m : s.materials) PutMaterial(w, m);
  w.Array(s.spheres);
  w.Array(s.cones);
  w.Put(static_cast<uint64_t>(s.meshes.size()));
  for (const TriangleMesh& m : s.meshes) PutMesh(w, m);
  w.Put(std::array<int32_t, 3>{s.width, s.height, s.max_depth});
  return std::move(w.out());
}

Scene DecodeScene(std::string_view bytes, uint64_t* hash) {
  if (bytes.size() < sizeof kMagic || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    throw RuntimeFailure("malformed scene message (" + std::to_string(bytes.size()) +
                         " bytes): not a scene");
  Reader r(bytes.substr(sizeof kMagic));
  Scene s;
  *hash = r.Get<uint64_t>();
  s.name = r.String();
  s.camera = r.Get<Camera>();
  s.background = r.Get<RGB>();
  s.ambient = r.Get<RGB>();
  s.lights = r.Array<PointLight>();
  const uint64_t materials = r.Get<uint64_t>();
  for (uint64_t i = 0; i < materials; ++i) s.materials.push_back(GetMaterial(r));
  s.spheres = r.Array<Sphere>();
  s.cones = r.Array<Cone>();
  const uint64_t meshes = r.Get<uint64_t>();
  for (uint64_t i = 0; i < meshes; ++i) s.meshes.push_back(GetMesh(r));
  const auto sizes = r.Get<std::array<int32_t, 3>>();
  s.width = sizes[0];
  s.height = sizes[1];
  s.max_depth = sizes[2];
  r.End();
  return s;
}

}  // namespace rowtrace
