// Wavefront OBJ and MTL through tinyobjloader. tinyobjloader reports few problems and
// none with a useful line, and its triangulation reads vertices through unchecked indices,
// so a scan of our own checks every face, normal and material reference first (with
// file:line), and the faces are triangulated here from tinyobjloader's untriangulated
// output. See docs/scene-format.md for how MTL materials map to ours.
#include <tiny_obj_loader.h>

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <string_view>
#include <unordered_map>

#include "core/color.h"
#include "core/error.h"
#include "scene/load_scene.h"
#include "scene/mesh_import.h"

namespace rowtrace {

namespace {

constexpr size_t kMaxFaceVertices = 255;  // tinyobjloader stores the count in a byte

bool IsBlank(char c) { return c == ' ' || c == '\t'; }

// The lines as tinyobjloader splits them: at "\n", "\r\n" or a lone "\r".
template <typename F>
void ForEachLine(const std::string& text, F&& f) {
  size_t pos = 0;
  int line = 0;
  while (pos < text.size()) {
    size_t end = pos;
    while (end < text.size() && text[end] != '\n' && text[end] != '\r') ++end;
    ++line;
    std::string_view s(text.data() + pos, end - pos);
    // tinyobjloader parses each line as a C string: a NUL byte ends it.
    const size_t nul = s.find('\0');
    if (nul != std::string_view::npos) s = s.substr(0, nul);
    size_t lead = 0;
    while (lead < s.size() && IsBlank(s[lead])) ++lead;
    f(s.substr(lead), line);
    if (end < text.size() && text[end] == '\r' && end + 1 < text.size() && text[end + 1] == '\n')
      ++end;
    pos = end + 1;
  }
}

bool IsCommand(std::string_view s, std::string_view word) {
  return s.size() > word.size() && s.substr(0, word.size()) == word && IsBlank(s[word.size()]);
}

std::string Printable(std::string_view s) {
  std::string out;
  for (char c : s.substr(0, 60)) out += (c >= 0x20 && c < 0x7f) ? c : '?';
  return out;
}

// mtllib's file names as tinyobjloader splits them: at spaces, '\' escaping the next byte.
std::vector<std::string> SplitMtllib(std::string_view s) {
  std::vector<std::string> names;
  std::string name;
  bool escaping = false;
  for (char c : s) {
    if (escaping) {
      escaping = false;
    } else if (c == '\\') {
      escaping = true;
      continue;
    } else if (c == ' ') {
      if (!name.empty()) names.push_back(name);
      name.clear();
      continue;
    }
    name += c;
  }
  if (!name.empty()) names.push_back(name);
  return names;
}

std::string ResolveBeside(const std::string& obj_path, const std::string& name) {
  const std::filesystem::path p(name);
  if (p.is_absolute()) return name;
  return (std::filesystem::path(obj_path).parent_path() / p).lexically_normal().string();
}

// What the scan learns about one MTL library: where each material starts and whether it
// says how to light it.
struct MtlInfo {
  std::string path;
  std::map<std::string, int> line_of;  // newmtl name -> line
  std::set<std::string> has_illum;
};

MtlInfo ScanMtl(const std::string& path, const std::string& text) {
  MtlInfo info;
  info.path = path;
  std::string current;
  ForEachLine(text, [&](std::string_view s, int line) {
    if (IsCommand(s, "newmtl")) {
      std::string_view name = s.substr(7);
      while (!name.empty() && IsBlank(name.front())) name.remove_prefix(1);
      const size_t e = name.find_first_of(" \t\r");
      current = std::string(name.substr(0, e));
      info.line_of.emplace(current, line);
    } else if (IsCommand(s, "illum")) {
      info.has_illum.insert(current);
    }
  });
  return info;
}

// The scan of the OBJ text: counts, and the first problem tinyobjloader would miss.
class ObjScanner {
 public:
  ObjScanner(const std::string& path, const std::string& text, SceneFiles& files)
      : path_(path), text_(text), files_(files) {}

  void Run() {
    // Positive indices may refer to vertices defined later in the file, so count first.
    ForEachLine(text_, [&](std::string_view s, int) {
      if (IsCommand(s, "v")) ++nv_;
      else if (IsCommand(s, "vn")) ++nvn_;
      else if (IsCommand(s, "vt")) ++nvt_;
    });
    long v = 0, vn = 0, vt = 0;  // defined so far, for relative (negative) indices
    ForEachLine(text_, [&](std::string_view s, int line) {
      if (IsCommand(s, "v")) {
        ++v;
      } else if (IsCommand(s, "vn")) {
        ++vn;
      } else if (IsCommand(s, "vt")) {
        ++vt;
      } else if (IsCommand(s, "f")) {
        Face(s.substr(2), line, v, vn, vt);
      } else if (IsCommand(s, "mtllib")) {
        for (const std::string& name : SplitMtllib(s.substr(7))) Library(name, line);
      } else if (s.substr(0, 6) == "usemtl") {
        std::string_view name = s.substr(6);
        while (!name.empty() && IsBlank(name.front())) name.remove_prefix(1);
        const size_t e = name.find_first_of(" \t\r");
        usemtl_.emplace_back(std::string(name.substr(0, e)), line);
      }
    });
  }

  // The line of the index-th (0-based) statement `word`, for reporting a bad value.
  int LineOf(std::string_view word, size_t index) const {
    size_t seen = 0;
    int found = 0;
    ForEachLine(text_, [&](std::string_view s, int line) {
      if (!found && IsCommand(s, word) && seen++ == index) found = line;
    });
    return found;
  }

  const std::vector<MtlInfo>& libraries() const { return libraries_; }
  size_t short_faces() const { return short_faces_; }  // faces of fewer than 3 corners
  const std::vector<std::pair<std::string, int>>& usemtl() const { return usemtl_; }

 private:
  [[noreturn]] void Fail(int line, const std::string& message) const {
    throw InputError(FileLoc{path_, line, 0}, message);
  }

  // One index of a face corner; `what` is "vertex", "texture coordinate" or "normal".
  void CheckIndex(std::string_view field, int line, long defined, long total, const char* what) {
    if (field.empty()) Fail(line, std::string("face has an empty ") + what + " index");
    const std::string buf(field);
    errno = 0;
    char* end = nullptr;
    const long idx = std::strtol(buf.c_str(), &end, 10);
    if (end == buf.c_str()) Fail(line, std::string("face has a bad ") + what + " index '" + Printable(field) + "'");
    if (errno == ERANGE || idx > INT_MAX || idx < -static_cast<long>(INT_MAX))
      Fail(line, std::string("face ") + what + " index " + Printable(field) + " is out of range");
    if (idx == 0) Fail(line, std::string("face ") + what + " index 0 (OBJ counts from 1)");
    if (idx > 0 && idx > total)
      Fail(line, std::string("face ") + what + " index " + std::to_string(idx) + " is out of range (the file has " +
                     std::to_string(total) + ")");
    if (idx < 0 && -idx > defined)
      Fail(line, std::string("face ") + what + " index " + std::to_string(idx) +
                     " reaches before the first (" + std::to_string(defined) + " defined so far)");
  }

  void Face(std::string_view s, int line, long v, long vn, long vt) {
    size_t corners = 0;
    size_t pos = 0;
    while (true) {
      while (pos < s.size() && (IsBlank(s[pos]) || s[pos] == '\r')) ++pos;
      if (pos >= s.size()) break;
      size_t end = pos;
      while (end < s.size() && !IsBlank(s[end]) && s[end] != '\r') ++end;
      const std::string_view corner = s.substr(pos, end - pos);
      pos = end;
      ++corners;
      // v, v/vt, v//vn or v/vt/vn
      const size_t slash1 = corner.find('/');
      CheckIndex(corner.substr(0, slash1), line, v, nv_, "vertex");
      if (slash1 == std::string_view::npos) continue;
      const std::string_view rest = corner.substr(slash1 + 1);
      const size_t slash2 = rest.find('/');
      const std::string_view tex = rest.substr(0, slash2);
      if (!tex.empty() || slash2 == std::string_view::npos)
        CheckIndex(tex, line, vt, nvt_, "texture coordinate");
      if (slash2 != std::string_view::npos) {
        const std::string_view normal = rest.substr(slash2 + 1);
        if (normal.find('/') != std::string_view::npos)
          Fail(line, "face corner '" + Printable(corner) + "' has more than three parts");
        CheckIndex(normal, line, vn, nvn_, "normal");
      }
    }
    if (corners < 3) ++short_faces_;
    if (corners > kMaxFaceVertices)
      Fail(line, "face has " + std::to_string(corners) + " vertices; at most " +
                     std::to_string(kMaxFaceVertices) + " are supported");
  }

  void Library(const std::string& name, int line) {
    const std::string resolved = ResolveBeside(path_, name);
    for (const auto& lib : libraries_)
      if (lib.path == resolved) return;
    const std::string& text = files_.Read(resolved, FileLoc{path_, line, 0}.ToString());
    libraries_.push_back(ScanMtl(resolved, text));
  }

  const std::string& path_;
  const std::string& text_;
  SceneFiles& files_;
  long nv_ = 0, nvn_ = 0, nvt_ = 0;
  std::vector<MtlInfo> libraries_;
  std::vector<std::pair<std::string, int>> usemtl_;
  size_t short_faces_ = 0;
};

// Serves mtllib names to tinyobjloader from SceneFiles (the scan has read them already).
class SceneFilesMaterialReader : public tinyobj::MaterialReader {
 public:
  SceneFilesMaterialReader(const std::string& obj_path, SceneFiles& files)
      : obj_path_(obj_path), files_(files) {}

  bool operator()(const std::string& name, std::vector<tinyobj::material_t>* materials,
                  std::map<std::string, int>* material_map, std::string* warn,
                  std::string* err) override {
    const std::string resolved = ResolveBeside(obj_path_, name);
    try {
      std::istringstream in(files_.Read(resolved, obj_path_));
      tinyobj::LoadMtl(material_map, materials, &in, warn, err);
      for (size_t i = loaded_from_.size(); i < materials->size(); ++i) loaded_from_.push_back(resolved);
      return true;
    } catch (const InputError& e) {
      if (err) *err += e.what();
      return false;
    }
  }

  // The library each material came from, by index.
  const std::vector<std::string>& loaded_from() const { return loaded_from_; }

 private:
  const std::string& obj_path_;
  SceneFiles& files_;
  std::vector<std::string> loaded_from_;
};

float Mean(const RGB& c) { return (c.r + c.g + c.b) / 3.0f; }

// An MTL colour, written as sRGB display values (what the modeller's swatch showed, as
// for NFF), decoded to linear.
RGB ToLinearRgb(const tinyobj::real_t* c) {
  return SrgbColorToLinear(
      RGB(static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2])));
}

bool Finite3(const tinyobj::real_t* c) {
  return std::isfinite(c[0]) && std::isfinite(c[1]) && std::isfinite(c[2]);
}

// MTL's illumination models, read as a Whitted tracer can:
//   0 colour only (Kd, unlit), 1 diffuse, 2 diffuse and highlight, 3 and 8 with mirror
//   reflection Ks, 4 and 9 glass (reflection and transparency), 5 reflection with Fresnel,
//   6 refraction, 7 refraction with Fresnel. Dissolve d < 1 transmits (1 - d) through a
//   filter Tf (white when Tf is black or absent), bent by Ni.
Material ToMaterial(const tinyobj::material_t& src, bool has_illum) {
  Material m;
  m.name = src.name;
  const int illum = has_illum ? src.illum : 2;
  m.pigment.color = ToLinearRgb(src.diffuse);
  const float d = std::clamp(static_cast<float>(src.dissolve), 0.0f, 1.0f);
  const RGB specular = ToLinearRgb(src.specular);
  m.ambient = Mean(ToLinearRgb(src.ambient));
  m.diffuse = d;
  m.specular = illum >= 2 ? Mean(specular) : 0.0f;
  m.shininess = std::max(1.0f, static_cast<float>(src.shininess));
  const bool mirror = illum >= 3 && illum <= 8 && illum != 9;
  if (mirror) m.reflection = specular;
  RGB filter = ToLinearRgb(src.transmittance);
  if (filter.IsBlack()) filter = RGB(1);
  if (d < 1) m.transmission = filter * (1 - d);
  if ((illum == 6 || illum == 7) && d >= 1) m.transmission = filter;
  m.ior = src.ior > 0 ? static_cast<float>(src.ior) : 1.0f;
  m.fresnel = illum == 5 || illum == 7;
  if (illum == 0) {  // the colour as it is, no lights
    m.ambient = 1;
    m.diffuse = 0;
    m.specular = 0;
  }
  return m;
}

Material DefaultMaterial() {
  Material m;
  m.name = "default";
  m.pigment.color = RGB(0.8f);
  m.ambient = 0.1f;
  m.diffuse = 0.9f;
  return m;
}

void Warn(const ImportOptions& options, const std::string& message) {
  if (options.warnings) {
    options.warnings->push_back(message);
  } else {
    std::fprintf(stderr, "warning: %s\n", message.c_str());
  }
}

}  // namespace

Scene ImportObj(const std::string& path, SceneFiles& files, const ImportOptions& options) {
  const std::string& text = files.Read(path);
  ObjScanner scan(path, text, files);
  scan.Run();

  tinyobj::attrib_t attrib;
  std::vector<tinyobj::shape_t> shapes;
  std::vector<tinyobj::material_t> materials;
  std::string warn, err;
  // Skin weights (`vw`) are not used, and tinyobjloader converts their joint ids from
  // float to int unchecked (undefined behaviour for large ones): comment them out,
  // keeping every other byte, so that line numbers stay the same.
  std::string filtered = text;
  ForEachLine(text, [&](std::string_view s, int) {
    if (IsCommand(s, "vw")) filtered[static_cast<size_t>(s.data() - text.data())] = '#';
  });
  SceneFilesMaterialReader reader(path, files);
  std::istringstream in(std::move(filtered));
  const bool ok = tinyobj::LoadObj(&attrib, &shapes, &materials, &warn, &err, &in, &reader,
                                   /*triangulate=*/false, /*default_vcols_fallback=*/false);
  if (!ok) {
    while (!err.empty() && (err.back() == '\n' || err.back() == '.')) err.pop_back();
    throw InputError(FileLoc{path, 0, 0}, err.empty() ? "cannot parse" : err);
  }

  Scene scene;
  scene.name = path;

  // Materials, each checked and reported at its `newmtl` line.
  std::map<std::string, int> material_index;
  for (size_t i = 0; i < materials.size(); ++i) {
    const tinyobj::material_t& src = materials[i];
    const std::string lib = i < reader.loaded_from().size() ? reader.loaded_from()[i] : path;
    const MtlInfo* info = nullptr;
    for (const auto& l : scan.libraries())
      if (l.path == lib) info = &l;
    int line = 0;
    if (info) {
      auto it = info->line_of.find(src.name);
      if (it != info->line_of.end()) line = it->second;
    }
    if (!Finite3(src.ambient) || !Finite3(src.diffuse) || !Finite3(src.specular) ||
        !Finite3(src.transmittance) || !std::isfinite(src.shininess) || !std::isfinite(src.ior) ||
        !std::isfinite(src.dissolve))
      throw InputError(FileLoc{lib, line, 0}, "material '" + Printable(src.name) + "' has a non-finite value");
    const bool has_illum = info && info->has_illum.count(src.name) > 0;
    const Material material = ToMaterial(src, has_illum);
    if (!material.pigment.color.IsFinite() || !std::isfinite(material.ambient) ||
        !std::isfinite(material.specular) || !material.reflection.IsFinite() ||
        !material.transmission.IsFinite())
      throw InputError(FileLoc{lib, line, 0},
                       "material '" + Printable(src.name) + "' has a colour too large to decode");
    material_index.emplace(src.name, static_cast<int>(scene.AddMaterial(material)));
  }
  for (const auto& [name, line] : scan.usemtl())
    if (!material_index.count(name))
      throw InputError(FileLoc{path, line, 0},
                       "usemtl '" + Printable(name) + "': no such material in the mtllib files");
  std::optional<MaterialId> default_material;
  auto material_of = [&](int id) -> MaterialId {
    if (id >= 0 && static_cast<size_t>(id) < materials.size()) return static_cast<MaterialId>(id);
    if (!default_material) default_material = scene.AddMaterial(DefaultMaterial());
    return *default_material;
  };

  const size_t nv = attrib.vertices.size() / 3;
  const size_t nn = attrib.normals.size() / 3;
  for (size_t i = 0; i < attrib.vertices.size(); ++i)
    if (!std::isfinite(attrib.vertices[i]))
      throw InputError(FileLoc{path, scan.LineOf("v", i / 3), 0}, "vertex has a non-finite coordinate");
  for (size_t i = 0; i < nn; ++i) {
    const Vec3f n(attrib.normals[3 * i], attrib.normals[3 * i + 1], attrib.normals[3 * i + 2]);
    if (!IsFinite(n) || !(Length(n) > 0))
      throw InputError(FileLoc{path, scan.LineOf("vn", i), 0}, "normal is zero or not finite");
  }

  size_t degenerate = 0;
  for (const tinyobj::shape_t& shape : shapes) {
    const tinyobj::mesh_t& sm = shape.mesh;
    size_t corners = 0;
    for (unsigned char n : sm.num_face_vertices) corners += n;
    if (corners != sm.indices.size() || sm.material_ids.size() != sm.num_face_vertices.size())
      throw InputError(FileLoc{path, 0, 0}, "shape '" + Printable(shape.name) + "': inconsistent faces");
    bool smooth = !sm.indices.empty();
    for (const tinyobj::index_t& ix : sm.indices) {
      if (ix.vertex_index < 0 || static_cast<size_t>(ix.vertex_index) >= nv)
        throw InputError(FileLoc{path, 0, 0}, "shape '" + Printable(shape.name) + "': vertex index out of range");
      if (ix.normal_index >= 0 && static_cast<size_t>(ix.normal_index) >= nn)
        throw InputError(FileLoc{path, 0, 0}, "shape '" + Printable(shape.name) + "': normal index out of range");
      if (ix.normal_index < 0) smooth = false;
    }

    TriangleMesh mesh;
    mesh.name = shape.name;
    // One vertex per distinct (position, normal) pair the shape uses.
    std::unordered_map<uint64_t, uint32_t> vertex_of;
    auto vertex = [&](const tinyobj::index_t& ix) {
      const uint64_t key = (static_cast<uint64_t>(static_cast<uint32_t>(ix.vertex_index)) << 32) |
                           (smooth ? static_cast<uint32_t>(ix.normal_index) : 0u);
      auto [it, added] = vertex_of.emplace(key, static_cast<uint32_t>(mesh.positions.size()));
      if (added) {
        const size_t v = static_cast<size_t>(ix.vertex_index);
        mesh.positions.emplace_back(attrib.vertices[3 * v], attrib.vertices[3 * v + 1],
                                    attrib.vertices[3 * v + 2]);
        if (smooth) {
          const size_t n = static_cast<size_t>(ix.normal_index);
          mesh.normals.push_back(Normalize(
              Vec3f(attrib.normals[3 * n], attrib.normals[3 * n + 1], attrib.normals[3 * n + 2])));
        }
      }
      return it->second;
    };
    std::vector<MaterialId> face_materials;
    bool one_material = true;
    size_t offset = 0;
    for (size_t f = 0; f < sm.num_face_vertices.size(); ++f) {
      const size_t count = sm.num_face_vertices[f];
      const MaterialId material = material_of(sm.material_ids[f]);
      // Fan triangulation from the first corner: exact for convex faces, which is what
      // OBJ writers produce; triangles of zero area are left out.
      for (size_t k = 1; k + 1 < count; ++k) {
        const tinyobj::index_t& a = sm.indices[offset];
        const tinyobj::index_t& b = sm.indices[offset + k];
        const tinyobj::index_t& c = sm.indices[offset + k + 1];
        auto pos = [&](const tinyobj::index_t& ix) {
          const size_t v = static_cast<size_t>(ix.vertex_index);
          return Vec3f(attrib.vertices[3 * v], attrib.vertices[3 * v + 1], attrib.vertices[3 * v + 2]);
        };
        const Vec3f e1 = pos(b) - pos(a), e2 = pos(c) - pos(a);
        const float area2 = Length(Cross(e1, e2));
        if (!(area2 > 1e-7f * Length(e1) * Length(e2)) || !std::isfinite(area2)) {
          ++degenerate;
          continue;
        }
        mesh.indices.insert(mesh.indices.end(), {vertex(a), vertex(b), vertex(c)});
        if (!face_materials.empty() && face_materials.front() != material) one_material = false;
        face_materials.push_back(material);
      }
      offset += count;
    }
    if (mesh.indices.empty()) continue;
    if (one_material) {
      mesh.material = face_materials.front();
    } else {
      mesh.face_materials = std::move(face_materials);
    }
    scene.meshes.push_back(std::move(mesh));
  }
  if (degenerate > 0)
    Warn(options, path + ": skipped " + std::to_string(degenerate) + " triangle" +
                      (degenerate == 1 ? "" : "s") + " of zero area");
  if (scan.short_faces() > 0)
    Warn(options, path + ": skipped " + std::to_string(scan.short_faces()) + " face" +
                      (scan.short_faces() == 1 ? "" : "s") + " of fewer than 3 corners");
  if (scene.materials.empty() && !scene.meshes.empty()) scene.AddMaterial(DefaultMaterial());
  return scene;
}

Scene LoadObjScene(const std::string& path, SceneFiles& files) {
  Scene scene = ImportObj(path, files);
  // OBJ has no camera or lights: look at the bounds from the front (+z, y up, as OBJ
  // modellers do) a little from the right and above, with a light beside the eye.
  const Bounds3f b = scene.Bounds();
  Vec3f center(0, 0, 0);
  float radius = 1;
  if (!b.Empty()) {
    center = b.Center();
    radius = std::max(0.5f * Length(b.Diagonal()), 1e-6f * std::max(1.0f, Length(center)));
  }
  Camera& c = scene.camera;
  c.fov_degrees = 40;
  c.fov_between_pixel_centres = false;
  c.left_handed = false;
  c.up = Vec3f(0, 1, 0);
  const Vec3f dir = Normalize(Vec3f(0.35f, 0.45f, 1.0f));
  const float distance = radius / std::sin(Radians(0.5f * c.fov_degrees)) * 1.05f;
  c.look_at = center;
  c.eye = center + dir * distance;
  scene.lights = {PointLight{center + Normalize(Vec3f(-0.5f, 1.0f, 0.8f)) * (2 * distance), RGB(1)}};
  scene.background = RGB(0.1f, 0.1f, 0.12f);
  scene.ambient = RGB(1);
  std::fprintf(stderr,
               "warning: %s: OBJ has no camera or lights; using a camera framing its bounds and "
               "one white light\n",
               path.c_str());
  return scene;
}

}  // namespace rowtrace
