#include "scene/scene.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "core/error.h"
#include "core/text.h"
#include "scene/checker.h"
#include "scene/scene_fields.h"
#include "scene/specular.h"

namespace rowtrace {

int Pigment::CellAt(const Vec3f& pos) const { return CheckerCellAt(*this, pos, nullptr); }

int Pigment::CellAt(const Vec3f& pos, uint64_t* key) const {
  return CheckerCellAt(*this, pos, key);
}

Material::SpecularWeights Material::SpecularAt(const Vec3f& dir, const Vec3f& n,
                                               bool entering) const {
  return SpecularWeightsOf(*this, dir, n, entering);
}

size_t Scene::TriangleCount() const {
  size_t n = 0;
  for (const auto& m : meshes) n += m.TriangleCount();
  return n;
}

Bounds3f Scene::Bounds() const {
  Bounds3f b;
  for (const auto& s : spheres) {
    const float r = std::abs(s.radius);
    b.Extend(s.center - Vec3f(r, r, r));
    b.Extend(s.center + Vec3f(r, r, r));
  }
  for (const auto& c : cones) {
    const float r = std::max(std::abs(c.base_radius), std::abs(c.apex_radius));
    b.Extend(c.base - Vec3f(r, r, r));
    b.Extend(c.base + Vec3f(r, r, r));
    b.Extend(c.apex - Vec3f(r, r, r));
    b.Extend(c.apex + Vec3f(r, r, r));
  }
  for (const auto& m : meshes)
    for (const auto& p : m.positions) b.Extend(p);
  for (const auto& d : discs) b.Extend(DiscBounds(d));
  for (const auto& x : boxes) {
    b.Extend(x.min);
    b.Extend(x.max);
  }
  return b;
}

Bounds3f DiscBounds(const Disc& d) {
  // The circle's reach along each axis, and a little for rounding.
  auto reach = [&](float n) {
    return d.outer * std::sqrt(std::max(0.0f, 1.0f - n * n)) * 1.0001f + 1e-6f * d.outer;
  };
  const Vec3f r(reach(d.normal.x), reach(d.normal.y), reach(d.normal.z));
  Bounds3f b;
  b.Extend(d.center - r);
  b.Extend(d.center + r);
  return b;
}

std::string ConeTooFlat(const Vec3f& base, const Vec3f& apex, float base_radius,
                        float apex_radius) {
  const float height = Length(apex - base), radius = std::max(base_radius, apex_radius);
  if (height >= kFlattestCone * radius) return {};
  char text[160];
  std::snprintf(text, sizeof text,
                "its height, %g, is under a millionth of its radius, %g (make a disc a polygon)",
                height, radius);
  return text;
}

std::string FirstOutOfRange(const Scene& scene, size_t sphere_begin, size_t cone_begin,
                            size_t mesh_begin) {
  for (size_t i = sphere_begin; i < scene.spheres.size(); ++i)
    if (!BallWithinRange(scene.spheres[i].center, scene.spheres[i].radius))
      return "sphere " + std::to_string(i);
  for (size_t i = cone_begin; i < scene.cones.size(); ++i) {
    const Cone& c = scene.cones[i];
    if (!BallWithinRange(c.base, c.base_radius) || !BallWithinRange(c.apex, c.apex_radius))
      return "cone " + std::to_string(i);
  }
  for (size_t i = mesh_begin; i < scene.meshes.size(); ++i)
    for (const Vec3f& p : scene.meshes[i].positions)
      if (!WithinCoordinateRange(p))
        return scene.meshes[i].name.empty() ? "a vertex of a mesh"
                                            : "a vertex of mesh '" + scene.meshes[i].name + "'";
  return {};
}

namespace {

void Check(bool ok, const std::string& what) {
  if (!ok) throw InputError("scene '" + what);  // what: the name, "': " and the problem
}

bool Finite(float v) { return std::isfinite(v); }

// Walks every field Fields lists and names the first number that is not finite, as
// "spheres[3].center": no NaN or infinity reaches the intersectors or the shading. The
// path is kept as steps and spelt out only for a bad number: scenes hold millions.
class FiniteCheck {
 public:
  template <typename T>
  void Field(const char* name, const T& x) {
    if (!bad_.empty()) return;
    const bool named = *name;
    if (named) Push(Step{name, 0});
    Visit(x);
    if (named) --depth_;
  }
  const std::string& bad() const { return bad_; }

 private:
  struct Step {
    const char* name;  // null: an index
    size_t index;
  };

  template <typename T>
  void Visit(const T& x) {
    if constexpr (std::is_same_v<T, float>) {
      if (!std::isfinite(x)) Bad();
    } else if constexpr (std::is_same_v<T, Vec3f> || std::is_same_v<T, RGB>) {
      if (!IsFiniteAll(x)) Bad();
    } else if constexpr (IsOptional<T>::value) {
      if (x) Visit(*x);
    } else if constexpr (IsVector<T>::value) {
      using E = typename T::value_type;
      if constexpr (!std::is_integral_v<E>)
        for (size_t i = 0; i < x.size() && bad_.empty(); ++i) {
          Push(Step{nullptr, i});
          Visit(x[i]);
          --depth_;
        }
    } else if constexpr (HasFields<T>) {
      Fields(*this, x);
    } else if constexpr (std::is_same_v<T, std::array<float, 8>>) {
      for (float f : x)
        if (!std::isfinite(f)) Bad();
    }
  }
  void Push(const Step& step) {
    if (depth_ == path_.size()) throw std::logic_error("FiniteCheck: fields nest too deep");
    path_[depth_++] = step;
  }
  void Bad() {
    for (size_t d = 0; d < depth_; ++d) {
      const Step& step = path_[d];
      if (!step.name) {
        bad_ += '[';
        bad_ += std::to_string(step.index);
        bad_ += ']';
        continue;
      }
      if (!bad_.empty()) bad_ += '.';
      bad_ += step.name;
    }
    if (bad_.empty()) bad_ = "a number";
  }
  static bool IsFiniteAll(const Vec3f& v) { return IsFinite(v); }
  static bool IsFiniteAll(const RGB& c) { return c.IsFinite(); }

  std::array<Step, 32> path_;  // path_[0, depth_): where the walk is
  size_t depth_ = 0;
  std::string bad_;
};

}  // namespace

void Scene::Validate() const {
  FiniteCheck finite;
  Fields(finite, *this);
  Check(finite.bad().empty(), name + "': " + finite.bad() + " is not finite");
  const size_t nmat = materials.size();
  Check(nmat > 0 || (spheres.empty() && cones.empty() && meshes.empty()),
        name + "': objects but no material");
  Check(IsFinite(camera.eye) && IsFinite(camera.look_at) && IsFinite(camera.up),
        name + "': camera has a non-finite coordinate");

  Check(Length(camera.look_at - camera.eye) > 0, name + "': camera eye equals look_at");
  Check(Length(Cross(camera.look_at - camera.eye, camera.up)) > 0,
        name + "': camera up is parallel to the view direction");
  Check(camera.fov_degrees > 0 && camera.fov_degrees < 180,
        name + "': field of view must be in (0, 180) degrees");
  // Per object, the message is made only for a bad one: VMD's scenes hold millions.
  for (size_t i = 0; i < spheres.size(); ++i) {
    const auto& s = spheres[i];
    if (!(IsFinite(s.center) && Finite(s.radius) && s.radius > 0))
      Check(false, name + "': sphere " + std::to_string(i) + " has a bad centre or radius");
    if (s.material >= nmat)
      Check(false, name + "': sphere " + std::to_string(i) + " material out of range");
  }
  for (size_t i = 0; i < cones.size(); ++i) {
    const auto& c = cones[i];
    if (!(IsFinite(c.base) && IsFinite(c.apex) && Finite(c.base_radius) && Finite(c.apex_radius) &&
          c.base_radius >= 0 && c.apex_radius >= 0 && (c.base_radius > 0 || c.apex_radius > 0) &&
          Length(c.apex - c.base) > 0))
      Check(false, name + "': cone " + std::to_string(i) + " is degenerate");
    const std::string flat = ConeTooFlat(c.base, c.apex, c.base_radius, c.apex_radius);
    if (!flat.empty()) Check(false, name + "': cone " + std::to_string(i) + ": " + flat);
    if (c.material >= nmat)
      Check(false, name + "': cone " + std::to_string(i) + " material out of range");
  }
  for (const auto& m : meshes) {
    Check(m.indices.size() % 3 == 0,
          name + "': mesh '" + m.name + "' index count not a multiple of 3");
    Check(m.normals.empty() || m.normals.size() == m.positions.size(),
          name + "': mesh '" + m.name + "' needs one normal per vertex");
    Check(m.face_materials.empty() || m.face_materials.size() == m.TriangleCount(),
          name + "': mesh '" + m.name + "' needs one material per triangle");
    Check(m.colors.empty() || m.colors.size() == m.positions.size(),
          name + "': mesh '" + m.name + "' needs one colour per vertex");
    Check(m.texcoords.empty() || m.texcoords.size() == m.positions.size(),
          name + "': mesh '" + m.name + "' needs one texture coordinate per vertex");
    for (const auto& c : m.colors)
      if (!c.IsFinite()) Check(false, name + "': mesh '" + m.name + "' has a non-finite colour");
    for (const auto& t : m.texcoords)
      if (!Finite(t.u) || !Finite(t.v))
        Check(false, name + "': mesh '" + m.name + "' has a non-finite texture coordinate");
    // Per element, the message is made only for a bad one: meshes run to millions.
    for (const auto& p : m.positions)
      if (!IsFinite(p)) Check(false, name + "': mesh '" + m.name + "' has a non-finite vertex");
    for (const auto& n : m.normals)
      if (!IsFinite(n)) Check(false, name + "': mesh '" + m.name + "' has a non-finite normal");
    for (uint32_t idx : m.indices)
      if (idx >= m.positions.size())
        Check(false, name + "': mesh '" + m.name + "' index out of range");
    Check(m.material < nmat || !m.face_materials.empty(),
          name + "': mesh '" + m.name + "' material out of range");
    for (MaterialId id : m.face_materials)
      if (id >= nmat) Check(false, name + "': mesh '" + m.name + "' material out of range");
  }
  for (const auto& l : lights) {
    Check(IsFinite(l.position) && l.color.IsFinite(), name + "': light has a non-finite value");
    Check(WithinCoordinateRange(l.position), name + "': a light lies" + kBeyondRange);
    Check(IsNamed(l.kind), name + "': a light of no known kind");
    Check(l.samples >= 1 && l.samples <= Light::kMaxSamples,
          name + "': a light's samples must be from 1 to " + std::to_string(Light::kMaxSamples));
    if (l.kind == LightKind::kSphere)
      Check(l.radius > 0 && BallWithinRange(l.position, l.radius),
            name + "': a sphere light needs a radius above 0, within range");
    if (l.kind == LightKind::kQuad)
      Check(Length(Cross(l.edge1, l.edge2)) > 0 && WithinCoordinateRange(l.position + l.edge1) &&
                WithinCoordinateRange(l.position + l.edge2),
            name + "': a quad light needs two edges that span a parallelogram, within range");
  }
  Check(occlusion.samples >= 0 && occlusion.samples <= AmbientOcclusion::kMaxSamples,
        name + "': ambient occlusion samples must be from 0 to " +
            std::to_string(AmbientOcclusion::kMaxSamples));
  Check(occlusion.distance > 0 && occlusion.direct_scale >= 0 &&
            std::min({occlusion.color.r, occlusion.color.g, occlusion.color.b}) >= 0,
        name + "': ambient occlusion needs a distance above 0 and no negative scale or colour");
  const std::string outside = FirstOutOfRange(*this, 0, 0, 0);
  Check(outside.empty(), name + "': " + outside + " reaches" + kBeyondRange);
  Check(WithinCoordinateRange(camera.eye) && WithinCoordinateRange(camera.look_at),
        name + "': camera lies" + kBeyondRange);
  for (const auto& mat : materials) {
    Check(mat.ior > 0 && Finite(mat.ior) && Finite(mat.shininess),
          name + "': material '" + mat.name + "' has a bad ior or shininess");
    Check(mat.texture < static_cast<int64_t>(textures.size()) &&
              mat.cutout < static_cast<int64_t>(textures.size()) &&
              mat.pigment.image < static_cast<int64_t>(textures.size()) && mat.texture >= -1 &&
              mat.cutout >= -1 && mat.pigment.image >= -1,
          name + "': material '" + mat.name + "' names a texture out of range");
  }
  CheckBrightness();
  for (const auto& t : textures)
    Check(t.width > 0 && t.height > 0 && t.depth > 0 &&
              t.rgba.size() == 4 * static_cast<size_t>(t.width) * static_cast<size_t>(t.height) *
                                   static_cast<size_t>(t.depth),
          name + "': texture '" + t.name + "' has the wrong number of texels");
  for (size_t i = 0; i < discs.size(); ++i) {
    const Disc& d = discs[i];
    if (!(std::abs(Length(d.normal) - 1) < 1e-3f && d.inner >= 0 && d.outer > d.inner))
      Check(false,
            name + "': disc " + std::to_string(i) + " needs a unit normal and inner < outer");
    if (!(BallWithinRange(d.center, d.outer)))
      Check(false, name + "': disc " + std::to_string(i) + " reaches" + kBeyondRange);
    if (d.material >= nmat)
      Check(false, name + "': disc " + std::to_string(i) + " material out of range");
  }
  for (size_t i = 0; i < boxes.size(); ++i) {
    const Box& b = boxes[i];
    if (!(b.min.x <= b.max.x && b.min.y <= b.max.y && b.min.z <= b.max.z))
      Check(false, name + "': box " + std::to_string(i) + " has a corner past its other");
    if (!(WithinCoordinateRange(b.min) && WithinCoordinateRange(b.max)))
      Check(false, name + "': box " + std::to_string(i) + " reaches" + kBeyondRange);
    if (b.material >= nmat)
      Check(false, name + "': box " + std::to_string(i) + " material out of range");
  }
  for (const auto& mat : materials)
    Check(
        mat.procedural.image < static_cast<int64_t>(textures.size()) && mat.procedural.image >= -1,
        name + "': material '" + mat.name + "' names a texture out of range");
  Check(look.fog != FogKind::kLinear || look.fog_end != look.fog_start,
        name + "': linear fog needs its start and end apart");
  uint32_t clipped_to = 0;
  for (const ClipRange& r : clip_ranges) {
    Check(r.first_object >= clipped_to && r.end_object > r.first_object &&
              r.end_object <= ObjectCount(),
          name + "': clip ranges overlap, are out of order or name objects out of range");
    Check(
        r.first_plane <= clip_planes.size() && r.plane_count <= clip_planes.size() - r.first_plane,
        name + "': a clip range names planes out of range");
    clipped_to = r.end_object;
  }
}

const ClipRange* Scene::ClipOf(uint32_t object) const {
  auto it = std::upper_bound(clip_ranges.begin(), clip_ranges.end(), object,
                             [](uint32_t o, const ClipRange& r) { return o < r.end_object; });
  return it != clip_ranges.end() && it->first_object <= object ? &*it : nullptr;
}

void Scene::CheckBrightness() const {
  // A ray tree of depth d adds up at most 2^d - 1 surfaces' light (reflection and
  // transmission weigh at most 1 each), each at most what its material sends with every
  // light shining on it at once. Under kBrightestSurface, no sum of 64 levels overflows a
  // float into a black pixel.
  double lights_sum = 0;
  for (size_t i = 0; i < lights.size(); ++i) {
    lights_sum += lights[i].color.MaxComponent();
    Check(lights_sum <= kBrightestSurface,
          name + "': the lights' colours add up to " + FormatNumber(lights_sum) + " by light " +
              std::to_string(i) + ", past the " + FormatNumber(kBrightestSurface) +
              " that shading can add up without overflow");
  }
  Check(background.MaxComponent() <= kBrightestSurface,
        name + "': the background is brighter than " + FormatNumber(kBrightestSurface));
  double vertex_colour = 0;
  for (const auto& m : meshes)
    for (const RGB& c : m.colors) vertex_colour = std::max<double>(vertex_colour, c.MaxComponent());
  for (const auto& mat : materials) {
    double pigment = std::max<double>(mat.pigment.color.MaxComponent(), vertex_colour);
    if (mat.pigment.checker_other)
      pigment = std::max<double>(pigment, mat.pigment.checker_other->MaxComponent());
    if (mat.pigment.image >= 0) pigment = std::max(pigment, 1.0);  // texels are at most 1
    const double sends = mat.ambient * static_cast<double>(ambient.MaxComponent()) * pigment +
                         lights_sum * (mat.diffuse * pigment + mat.specular);
    Check(sends <= kBrightestSurface,
          name + "': material '" + mat.name + "' sends up to " + FormatNumber(sends) +
              " under the scene's lights, past the " + FormatNumber(kBrightestSurface) +
              " that shading can add up without overflow");
  }
}

TexCoord TexCoordOnRay(const TriangleMesh& mesh, uint32_t triangle, const Vec3f& org,
                       const Vec3f& dir) {
  const uint32_t* tri = &mesh.indices[3 * static_cast<size_t>(triangle)];
  auto d3 = [](const Vec3f& p) { return std::array<double, 3>{p.x, p.y, p.z}; };
  auto sub = [](const std::array<double, 3>& a, const std::array<double, 3>& b) {
    return std::array<double, 3>{a[0] - b[0], a[1] - b[1], a[2] - b[2]};
  };
  auto cross = [](const std::array<double, 3>& a, const std::array<double, 3>& b) {
    return std::array<double, 3>{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                                 a[0] * b[1] - a[1] * b[0]};
  };
  auto dot = [](const std::array<double, 3>& a, const std::array<double, 3>& b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  };
  const auto a = d3(mesh.positions[tri[0]]);
  const auto e1 = sub(d3(mesh.positions[tri[1]]), a), e2 = sub(d3(mesh.positions[tri[2]]), a);
  const auto d = d3(dir), s = sub(d3(org), a);
  const auto p = cross(d, e2), q = cross(s, e1);
  const double det = dot(e1, p);
  const double u = det != 0 ? dot(s, p) / det : 0, v = det != 0 ? dot(d, q) / det : 0;
  const double w = 1 - u - v;
  const TexCoord& ta = mesh.texcoords[tri[0]];
  const TexCoord& tb = mesh.texcoords[tri[1]];
  const TexCoord& tc = mesh.texcoords[tri[2]];
  // A ray grazing the plane can give barycentrics past float's range: no texel there.
  auto to_float = [](double x) { return std::abs(x) < 1e30 ? static_cast<float>(x) : 0.0f; };
  return TexCoord{to_float(ta.u * w + tb.u * u + tc.u * v),
                  to_float(ta.v * w + tb.v * u + tc.v * v)};
}

bool CutAway(const Scene& scene, const TriangleMesh& mesh, uint32_t triangle, const Vec3f& org,
             const Vec3f& dir) {
  const Material& m = scene.materials[mesh.MaterialOf(triangle)];
  if (m.cutout < 0 || mesh.texcoords.empty()) return false;
  const TexCoord t = TexCoordOnRay(mesh, triangle, org, dir);
  return scene.textures[static_cast<size_t>(m.cutout)].AlphaAt(t.u, t.v) < kCutOutOpacity;
}

}  // namespace rowtrace
