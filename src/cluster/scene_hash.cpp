#include "cluster/scene_hash.h"

#include <cstdio>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "core/error.h"
#include "core/fnv1a.h"
#include "scene/scene_fields.h"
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

// Hashes the fields Fields lists, each by value (floats by their bits, bools as 0 or 1),
// vectors with their length.
struct SceneHasher {
  Hasher& h;

  template <typename T>
  void Field(const char*, const T& x) {
    if constexpr (std::is_same_v<T, std::string>) {
      h.S(x);
    } else if constexpr (IsOptional<T>::value) {
      h.B(x.has_value());
      if (x) Field("", *x);
    } else if constexpr (IsVector<T>::value) {
      using E = typename T::value_type;
      h.I(x.size());
      if constexpr (std::is_integral_v<E>) {
        h.Bytes(x.data(), x.size() * sizeof(E));  // indices and texels: millions, in one go
      } else {
        for (const E& e : x) Field("", e);
      }
    } else if constexpr (HasFields<T>) {
      Fields(*this, x);
    } else if constexpr (std::is_same_v<T, Vec3f>) {
      h.V(x);
    } else if constexpr (std::is_same_v<T, RGB>) {
      h.C(x);
    } else if constexpr (std::is_same_v<T, float>) {
      h.F(x);
    } else if constexpr (std::is_same_v<T, bool>) {
      h.B(x);
    } else if constexpr (std::is_enum_v<T>) {
      h.I(static_cast<uint64_t>(x));
    } else if constexpr (std::is_integral_v<T>) {
      h.I(static_cast<uint64_t>(static_cast<int64_t>(x)));
    } else {
      for (const auto& e : x) Field("", e);  // std::array
    }
  }
};

}  // namespace

uint64_t HashScene(const Scene& s) {
  Hasher h;
  SceneHasher hasher{h};
  Fields(hasher, s);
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
  h.List(frame_scene.lights, [&](const Light& l) { h.V(l.position); });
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
