#include "scene/mesh_import.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>

#include "core/error.h"

namespace rowtrace {

Scene ImportMeshFile(const std::string& path, SceneFiles& files, const ImportOptions& options) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".nff") return ImportNff(path, files, options);
  if (ext == ".obj") return ImportObj(path, files, options);
  throw InputError(path + ": cannot import '" + ext + "' files (known: .nff .obj)");
}

void AppendScene(Scene& into, const Scene& from, const Transform& t) {
  if (!t.IsAffine()) throw InputError("transform is not affine (last row must be 0 0 0 1)");
  if (!t.IsFinite()) throw InputError("transform has a non-finite entry");
  const double det = t.Determinant();
  if (!(std::abs(det) > 1e-30) || !std::isfinite(det))
    throw InputError("transform is singular (it flattens the geometry)");
  const bool mirrors = det < 0;
  const std::optional<double> uniform = t.UniformScale();
  if ((!from.spheres.empty() || !from.cones.empty()) && !uniform)
    throw InputError(std::string("transform scales non-uniformly or shears, which would make ") +
                     (from.spheres.empty() ? "a cone" : "a sphere") + " elliptical");

  const auto base = static_cast<MaterialId>(into.materials.size());
  const auto texture_base = static_cast<int32_t>(into.textures.size());
  into.materials.insert(into.materials.end(), from.materials.begin(), from.materials.end());
  for (size_t i = base; i < into.materials.size(); ++i) {
    if (into.materials[i].texture >= 0) into.materials[i].texture += texture_base;
    if (into.materials[i].cutout >= 0) into.materials[i].cutout += texture_base;
    if (into.materials[i].pigment.image >= 0) into.materials[i].pigment.image += texture_base;
  }
  into.textures.insert(into.textures.end(), from.textures.begin(), from.textures.end());

  const float scale = uniform ? static_cast<float>(*uniform) : 1.0f;
  into.spheres.reserve(into.spheres.size() + from.spheres.size());
  for (Sphere s : from.spheres) {
    s.center = t.Point(s.center);
    s.radius *= scale;
    s.material += base;
    into.spheres.push_back(s);
  }
  into.cones.reserve(into.cones.size() + from.cones.size());
  for (Cone c : from.cones) {
    c.base = t.Point(c.base);
    c.apex = t.Point(c.apex);
    c.base_radius *= scale;
    c.apex_radius *= scale;
    c.material += base;
    into.cones.push_back(c);
  }
  for (const TriangleMesh& src : from.meshes) {
    TriangleMesh m;
    m.name = src.name;
    m.material = src.material + base;
    m.positions.reserve(src.positions.size());
    for (const Vec3f& p : src.positions) m.positions.push_back(t.Point(p));
    m.normals.reserve(src.normals.size());
    for (const Vec3f& n : src.normals) m.normals.push_back(t.Normal(n));
    m.indices = src.indices;
    if (mirrors)
      for (size_t i = 0; i + 2 < m.indices.size(); i += 3)
        std::swap(m.indices[i + 1], m.indices[i + 2]);
    m.face_materials.reserve(src.face_materials.size());
    for (MaterialId id : src.face_materials) m.face_materials.push_back(id + base);
    m.colors = src.colors;
    m.texcoords = src.texcoords;
    into.meshes.push_back(std::move(m));
  }
}

void AppendLights(Scene& into, const Scene& from, const Transform& t) {
  for (Light l : from.lights) {
    const Vec3f corner1 = t.Point(l.position + l.edge1), corner2 = t.Point(l.position + l.edge2);
    l.position = t.Point(l.position);
    l.edge1 = corner1 - l.position;
    l.edge2 = corner2 - l.position;
    into.lights.push_back(l);
  }
}

}  // namespace rowtrace
