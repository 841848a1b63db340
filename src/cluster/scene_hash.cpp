#include "cluster/scene_hash.h"

#include <cstdio>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "core/error.h"
#include "core/fnv1a.h"
#include "scene/scene_wire.h"

namespace rowtrace {
namespace {

class Hasher {
 public:
  explicit Hasher(uint64_t start = kFnv1aStart) : h_(start) {}
  void Bytes(const void* data, size_t n) { h_ = Fnv1a(data, n, h_); }
  void F(float v) { Bytes(&v, sizeof v); }
  void I(uint64_t v) { Bytes(&v, sizeof v); }
  void B(bool v) { I(v ? 1 : 0); }
  void V(const Vec3f& v) {
    F(v.x);
    F(v.y);
    F(v.z);
  }
  void C(const RGB& c) {
    F(c.r);
    F(c.g);
    F(c.b);
  }
  void S(const std::string& s) {
    I(s.size());
    Bytes(s.data(), s.size());
  }
  template <typename T, typename Fn>
  void List(const std::vector<T>& items, Fn each) {
    I(items.size());
    for (const T& item : items) each(item);
  }
  uint64_t value() const { return h_; }

 private:
  uint64_t h_;
};

}  // namespace

uint64_t HashScene(const Scene& s) {
  Hasher h;
  h.S(s.name);
  h.V(s.camera.eye);
  h.V(s.camera.look_at);
  h.V(s.camera.up);
  h.F(s.camera.fov_degrees);
  h.B(s.camera.fov_between_pixel_centres);
  h.B(s.camera.left_handed);
  h.C(s.background);
  h.C(s.ambient);
  h.List(s.lights, [&](const PointLight& l) {
    h.V(l.position);
    h.C(l.color);
  });
  h.List(s.materials, [&](const Material& m) {
    h.S(m.name);
    h.C(m.pigment.color);
    h.B(m.pigment.checker_other.has_value());
    if (m.pigment.checker_other) h.C(*m.pigment.checker_other);
    h.F(m.pigment.cell);
    h.F(m.ambient);
    h.F(m.diffuse);
    h.F(m.specular);
    h.F(m.shininess);
    h.C(m.reflection);
    h.C(m.transmission);
    h.F(m.ior);
    h.B(m.fresnel);
    if (m.texture >= 0 || m.cutout >= 0 || m.pigment.image >= 0) {  // as for meshes' colours
      h.I(static_cast<uint64_t>(m.texture));
      h.I(static_cast<uint64_t>(m.cutout));
      h.I(static_cast<uint64_t>(m.pigment.image));
      for (float f : m.pigment.image_from_world) h.F(f);
    }
  });
  h.List(s.spheres, [&](const Sphere& sp) {
    h.V(sp.center);
    h.F(sp.radius);
    h.I(sp.material);
    h.B(sp.inside_only);
  });
  h.List(s.cones, [&](const Cone& c) {
    h.V(c.base);
    h.F(c.base_radius);
    h.V(c.apex);
    h.F(c.apex_radius);
    h.I(c.material);
    h.B(c.inside_only);
  });
  h.List(s.meshes, [&](const TriangleMesh& m) {
    h.S(m.name);
    h.List(m.positions, [&](const Vec3f& p) { h.V(p); });
    h.List(m.normals, [&](const Vec3f& n) { h.V(n); });
    h.I(m.indices.size());
    h.Bytes(m.indices.data(), m.indices.size() * sizeof(uint32_t));
    h.I(m.material);
    h.I(m.face_materials.size());
    h.Bytes(m.face_materials.data(), m.face_materials.size() * sizeof(MaterialId));
    // Hashed only where present, so that the hashes of scenes without them stay as they were.
    if (!m.colors.empty() || !m.texcoords.empty()) {
      h.List(m.colors, [&](const RGB& c) { h.C(c); });
      h.List(m.texcoords, [&](const TexCoord& t) {
        h.F(t.u);
        h.F(t.v);
      });
    }
  });
  h.I(static_cast<uint64_t>(s.width));
  h.I(static_cast<uint64_t>(s.height));
  h.I(static_cast<uint64_t>(s.max_depth));
  if (!s.textures.empty()) {
    h.List(s.textures, [&](const Texture& t) {
      h.S(t.name);
      h.I(static_cast<uint64_t>(t.width));
      h.I(static_cast<uint64_t>(t.height));
      h.B(t.grey_alpha);
      h.Bytes(t.rgba.data(), t.rgba.size());
    });
  }
  return h.value();
}

uint64_t HashFrame(uint64_t sequence, int frame, const Scene& frame_scene,
                   const std::vector<Transform>& object_transforms) {
  Hasher h(sequence);
  h.I(static_cast<uint64_t>(frame));
  const Camera& c = frame_scene.camera;
  h.V(c.eye);
  h.V(c.look_at);
  h.V(c.up);
  h.F(c.fov_degrees);
  h.List(frame_scene.lights, [&](const PointLight& l) { h.V(l.position); });
  h.List(object_transforms, [&](const Transform& t) { h.Bytes(t.m, sizeof t.m); });
  return h.value();
}

Scene DecodeCheckedScene(std::string_view bytes, uint64_t* hash) {
  uint64_t sent = 0;
  Scene scene = DecodeScene(bytes, &sent);
  const uint64_t got = HashScene(scene);
  if (got != sent) {
    char line[160];
    std::snprintf(line, sizeof line,
                  "the scene received from rank 0 fails its hash check (%016llx, sent as %016llx)",
                  static_cast<unsigned long long>(got), static_cast<unsigned long long>(sent));
    throw RuntimeFailure(line);
  }
  *hash = got;
  return scene;
}

}  // namespace rowtrace
