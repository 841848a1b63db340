// Wavefront OBJ and MTL through tinyobjloader. tinyobjloader reports few problems and
// none with a useful line, and its triangulation reads vertices through unchecked indices,
// so a scan of our own checks every face, normal and material reference first (with
// file:line), and the faces are triangulated here from tinyobjloader's untriangulated
// output. Problems a reader can recover from (a missing MTL file, an unknown material, a
// zero normal) are warnings with a fallback, or errors with ImportOptions::strict. See
// docs/scene-format.md for how MTL materials map to ours.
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
#include <tuple>
#include <unordered_map>

#include "core/color.h"
#include "core/error.h"
#include "core/progress.h"
#include "scene/load_scene.h"
#include "scene/mesh_import.h"
#include "scene/obj_geometry.h"
#include "scene/polygon_triangulation.h"

namespace rowtrace {

namespace {

bool IsBlank(char c) { return c == ' ' || c == '\t'; }

// A name that runs to the end of the line (`usemtl`, `newmtl`, a texture file), trimmed.
std::string_view RestOfLine(std::string_view s) {
  while (!s.empty() && (IsBlank(s.front()) || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (IsBlank(s.back()) || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

// tinyobjloader takes a `usemtl` name up to the first blank and a `newmtl` name to the end
// of the line, untrimmed: names are handed to it with their inner blanks as control bytes,
// and turned back after.
char Joined(char c) { return c == ' ' ? '\x1f' : c == '\t' ? '\x1e' : c; }

std::string Unjoined(std::string name) {
  for (char& c : name) c = c == '\x1f' ? ' ' : c == '\x1e' ? '\t' : c;
  return std::string(RestOfLine(name));
}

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

// The statements of the OBJ specification (free-form geometry included, which is not
// drawn), and skin weights.
bool KnownStatement(std::string_view word) {
  static const char* const kWords[] = {
      "v",     "vt",    "vn",     "vp",     "f",      "l",        "p",          "o",
      "g",     "s",     "mg",     "usemtl", "mtllib", "vw",       "cstype",     "deg",
      "bmat",  "step",  "curv",   "curv2",  "surf",   "parm",     "trim",       "hole",
      "scrv",  "sp",    "end",    "con",    "bevel",  "c_interp", "d_interp",   "lod",
      "ctech", "stech", "maplib", "usemap", "call",   "csh",      "shadow_obj", "trace_obj"};
  for (const char* w : kWords)
    if (word == w) return true;
  return false;
}

bool IsCommand(std::string_view s, std::string_view word) {
  return s.size() > word.size() && s.substr(0, word.size()) == word && IsBlank(s[word.size()]);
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

// `name` beside `obj_path`; `\\` separates folders as `/` does (files from Windows tools).
std::string ResolveBeside(const std::string& obj_path, std::string name) {
  std::replace(name.begin(), name.end(), '\\', '/');
  const std::filesystem::path p(name);
  if (p.is_absolute()) return name;
  return (std::filesystem::path(obj_path).parent_path() / p).lexically_normal().string();
}

void Warn(const ImportOptions& options, const std::string& message) {
  if (options.warnings) {
    options.warnings->push_back(message);
  } else {
    std::fprintf(stderr, "warning: %s\n", message.c_str());
  }
}

// Problems a reader can recover from, each kind reported once: its first occurrence at
// file:line, with how many more followed. With `strict` the first is an InputError.
class ObjProblems {
 public:
  ObjProblems(const ImportOptions& options, bool strict) : options_(options), strict_(strict) {}

  void Add(const std::string& kind, const FileLoc& loc, const std::string& message) {
    if (strict_) throw InputError(loc, message + " (an error with --strict)");
    for (Kind& k : kinds_)
      if (k.kind == kind) {
        ++k.more;
        return;
      }
    kinds_.push_back(Kind{kind, loc.ToString() + ": " + message, 0});
  }
  void Report() const {
    for (const Kind& k : kinds_)
      Warn(options_,
           k.first + (k.more ? " (and " + std::to_string(k.more) + " more like it)" : ""));
  }

 private:
  struct Kind {
    std::string kind, first;
    size_t more;
  };
  const ImportOptions& options_;
  bool strict_;
  std::vector<Kind> kinds_;
};

// What the scan learns about one MTL library: where each material starts and whether it
// says how to light it.
struct MtlInfo {
  std::string path;
  std::map<std::string, int> line_of;  // newmtl name -> line
  std::set<std::string> has_illum;
  // map_Kd and map_d: the file name (the rest of the line when it has no options) and line.
  std::map<std::string, std::pair<std::string, int>> map_kd, map_d;
};

// The text of an MTL library as tinyobjloader is given it: `newmtl` names trimmed, their
// inner blanks joined.
std::string JoinMtlNames(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  ForEachLine(text, [&](std::string_view s, int) {
    if (IsCommand(s, "newmtl")) {
      std::string name(RestOfLine(s.substr(7)));
      for (char& c : name) c = Joined(c);
      out += "newmtl " + name;
    } else {
      out += s;
    }
    out += '\n';
  });
  return out;
}

MtlInfo ScanMtl(const std::string& path, const std::string& text) {
  MtlInfo info;
  info.path = path;
  std::string current;
  ForEachLine(text, [&](std::string_view s, int line) {
    if (IsCommand(s, "newmtl")) {
      current = std::string(RestOfLine(s.substr(7)));
      info.line_of.emplace(current, line);
    } else if (IsCommand(s, "illum")) {
      info.has_illum.insert(current);
    } else if (IsCommand(s, "map_Kd") || IsCommand(s, "map_d")) {
      const std::string_view name = RestOfLine(s.substr(s[4] == 'K' ? 7 : 6));
      if (!name.empty() && name.front() != '-')
        (s[4] == 'K' ? info.map_kd : info.map_d)[current] = {std::string(name), line};
    }
  });
  return info;
}

// The scan of the OBJ text: counts, and the first problem tinyobjloader would miss.
class ObjScanner {
 public:
  ObjScanner(const std::string& path, const std::string& text, SceneFiles& files,
             ObjProblems& problems)
      : path_(path), text_(text), files_(files), problems_(problems) {}

  void Run() {
    // Positive indices may refer to vertices defined later in the file, so count first.
    ForEachLine(text_, [&](std::string_view s, int) {
      if (IsCommand(s, "v"))
        ++nv_;
      else if (IsCommand(s, "vn"))
        ++nvn_;
      else if (IsCommand(s, "vt"))
        ++nvt_;
    });
    if (const size_t nul = text_.find('\0'); nul != std::string::npos)
      Fail(LineAt(nul), "not OBJ text: a NUL byte");
    long v = 0, vn = 0, vt = 0;  // defined so far, for relative (negative) indices
    int known = 0, first_unknown = 0;
    std::string_view unknown_word;
    ForEachLine(text_, [&](std::string_view s, int line) {
      if (s.empty() || s[0] == '#') return;
      const std::string_view word = s.substr(0, std::min(s.find_first_of(" \t"), s.size()));
      if (!KnownStatement(word)) {
        // Exporters write statements of their own; bytes no OBJ statement has are garbage.
        for (char c : word)
          if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_'))
            Fail(line, "not OBJ text: " + Quoted(word));
        if (!first_unknown) first_unknown = line, unknown_word = word;
        problems_.Add("statement", FileLoc{path_, line, 0},
                      "unknown statement " + Quoted(word) + "; skipped");
        return;
      }
      ++known;
      if (word == "v" || word == "vn" || word == "vt") {  // a bare one too
        if (word == "v") Numbers(s.substr(1), line, "vertex", 3);
        if (word == "vn") Numbers(s.substr(2), line, "normal", 3);
        if (word == "vt") Numbers(s.substr(2), line, "texture coordinate", 1);
      }
      if (IsCommand(s, "v")) {
        ++v;
      } else if (IsCommand(s, "vn")) {
        ++vn;
      } else if (IsCommand(s, "vt")) {
        ++vt;
      } else if (IsCommand(s, "f")) {
        Face(s.substr(2), line, v, vn, vt);
      } else if (IsCommand(s, "mtllib")) {
        names_library_ = true;
        for (const std::string& name : SplitMtllib(s.substr(7))) Library(name, line);
      } else if (s.substr(0, 6) == "usemtl") {
        usemtl_.emplace_back(std::string(RestOfLine(s.substr(6))), line);
      }
    });
    if (known == 0 && first_unknown)
      Fail(first_unknown,
           "not an OBJ file: no statement it knows, and " + Quoted(unknown_word) + " is none");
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
  bool names_library() const { return names_library_; }  // has an `mtllib`, found or not
  size_t short_faces() const { return short_faces_; }    // faces of fewer than 3 corners
  const std::vector<std::pair<std::string, int>>& usemtl() const { return usemtl_; }
  // The corners of each face of 3 or more, in the order of the file (tinyobjloader keeps
  // only the low byte of the count).
  const std::vector<uint32_t>& face_sizes() const { return face_sizes_; }

 private:
  [[noreturn]] void Fail(int line, const std::string& message) const {
    throw InputError(FileLoc{path_, line, 0}, message);
  }

  // The line of byte `offset` of the text.
  int LineAt(size_t offset) const {
    int line = 1;
    for (size_t i = 0; i < offset; ++i)
      if (text_[i] == '\n' || (text_[i] == '\r' && (i + 1 >= text_.size() || text_[i + 1] != '\n')))
        ++line;
    return line;
  }

  // The numbers of a v, vn or vt statement, at least `need` of them. tinyobjloader takes
  // the number at the start of each field (3.1+e2 is 3.1, as assimp reads it too) and 0
  // for a field with none: that, and nan or inf, are errors here.
  void Numbers(std::string_view rest, int line, const char* what, int need) const {
    int count = 0;
    size_t i = 0;
    while (i < rest.size()) {
      while (i < rest.size() && IsBlank(rest[i])) ++i;
      if (i >= rest.size() || rest[i] == '#') break;
      size_t end = i;
      while (end < rest.size() && !IsBlank(rest[end])) ++end;
      const std::string_view field = rest.substr(i, end - i);
      size_t d = field[0] == '+' || field[0] == '-' ? 1 : 0;
      if (d < field.size() && field[d] == '.') ++d;
      if (d >= field.size() || !std::isdigit(static_cast<unsigned char>(field[d]))) {
        std::string lower(field.substr(field[0] == '+' || field[0] == '-' ? 1 : 0));
        for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        Fail(line, std::string(what) +
                       (lower.rfind("nan", 0) == 0 || lower.rfind("inf", 0) == 0
                            ? " has a non-finite coordinate "
                            : " has a malformed number ") +
                       Quoted(field));
      }
      ++count;
      i = end;
    }
    if (count < need)
      Fail(line, std::string(what) + " needs " + std::to_string(need) +
                     (need == 1 ? " number" : " numbers") + ", and has " + std::to_string(count));
  }

  // One index of a face corner; `what` is "vertex", "texture coordinate" or "normal".
  void CheckIndex(std::string_view field, int line, long defined, long total, const char* what) {
    if (field.empty()) Fail(line, std::string("face has an empty ") + what + " index");
    const std::string buf(field);
    errno = 0;
    char* end = nullptr;
    const long idx = std::strtol(buf.c_str(), &end, 10);
    if (end == buf.c_str())
      Fail(line, std::string("face has a bad ") + what + " index " + Quoted(field) + "");
    if (errno == ERANGE || idx > INT_MAX || idx < -static_cast<long>(INT_MAX))
      Fail(line, std::string("face ") + what + " index " + std::string(field.substr(0, 60)) +
                     " is out of range");
    if (idx == 0) Fail(line, std::string("face ") + what + " index 0 (OBJ counts from 1)");
    if (idx > 0 && idx > total)
      Fail(line, std::string("face ") + what + " index " + std::to_string(idx) +
                     " is out of range (the file has " + std::to_string(total) + ")");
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
          Fail(line, "face corner " + Quoted(corner) + " has more than three parts");
        CheckIndex(normal, line, vn, nvn_, "normal");
      }
    }
    if (corners < 3)
      ++short_faces_;
    else
      face_sizes_.push_back(static_cast<uint32_t>(corners));
  }

  void Library(const std::string& name, int line) {
    const std::string resolved = ResolveBeside(path_, name);
    for (const auto& lib : libraries_)
      if (lib.path == resolved) return;
    if (!files_.Has(resolved)) {
      problems_.Add("mtllib", FileLoc{path_, line, 0},
                    "mtllib " + Quoted(name) + ": no such file; its materials are the default one");
      return;
    }
    const std::string& text = files_.Read(resolved, FileLoc{path_, line, 0}.ToString());
    libraries_.push_back(ScanMtl(resolved, text));
  }

  const std::string& path_;
  const std::string& text_;
  SceneFiles& files_;
  ObjProblems& problems_;
  long nv_ = 0, nvn_ = 0, nvt_ = 0;
  std::vector<MtlInfo> libraries_;
  std::vector<std::pair<std::string, int>> usemtl_;
  std::vector<uint32_t> face_sizes_;
  size_t short_faces_ = 0;
  bool names_library_ = false;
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
    if (!files_.Has(resolved)) return false;  // the scan has warned
    try {
      std::istringstream in(JoinMtlNames(files_.Read(resolved, obj_path_)));
      tinyobj::LoadMtl(material_map, materials, &in, warn, err);
      for (size_t i = loaded_from_.size(); i < materials->size(); ++i)
        loaded_from_.push_back(resolved);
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

}  // namespace

namespace {

// The index of the first `v` with a coordinate not finite or beyond kMaxCoordinate, or -1.
long FirstBadVertex(const std::vector<float>& vertices) {
  for (size_t i = 0; i < vertices.size(); ++i)
    if (!(std::abs(vertices[i]) <= kMaxCoordinate)) return static_cast<long>(i / 3);
  return -1;
}

// The index of the first `v` whose colour is not finite or too large to decode, or -1.
long FirstBadColor(const std::vector<float>& colors) {
  for (size_t i = 0; i < colors.size(); ++i)
    if (!(std::abs(colors[i]) <= 1e6f)) return static_cast<long>(i / 3);
  return -1;
}

// The index of the first `vn` that is zero or not finite, or -1.
long FirstBadNormal(const std::vector<float>& normals) {
  for (size_t i = 0; i < normals.size() / 3; ++i) {
    const Vec3f n(normals[3 * i], normals[3 * i + 1], normals[3 * i + 2]);
    if (!IsFinite(n) || !(Length(n) > 0)) return static_cast<long>(i);
  }
  return -1;
}

// One mesh vertex per distinct (position, normal, texture coordinate) a shape uses,
// numbered in the order of first use: the first of each position in an array, any further
// one in a map.
class VertexRemap {
 public:
  explicit VertexRemap(size_t positions) : first_(positions, Entry{kNone, 0}) {}

  // The mesh vertex of position `v` with attribute key `key`, and whether it is new.
  std::pair<uint32_t, bool> Find(int32_t v, uint32_t key, uint32_t next) {
    Entry& e = first_[static_cast<size_t>(v)];
    if (e.vertex == kNone) {
      e = Entry{next, key};
      touched_.push_back(v);
      return {next, true};
    }
    if (e.key == key) return {e.vertex, false};
    auto [it, added] =
        more_.emplace((static_cast<uint64_t>(static_cast<uint32_t>(v)) << 32) | key, next);
    return {it->second, added};
  }
  // Forgets the shape's vertices, for the next shape.
  void Clear() {
    for (int32_t v : touched_) first_[static_cast<size_t>(v)].vertex = kNone;
    touched_.clear();
    more_.clear();
  }

 private:
  static constexpr uint32_t kNone = 0xffffffffu;
  struct Entry {
    uint32_t vertex;
    uint32_t key;
  };
  std::vector<Entry> first_;
  std::vector<int32_t> touched_;
  std::unordered_map<uint64_t, uint32_t> more_;
};

// Turns the file's shapes into meshes: faces triangulated (TriangulatePolygon), zero-area
// triangles left out (counted in `degenerate`), materials from MTL by index or the default
// one, a zero or non-finite `vn` replaced by the triangle's own normal.
class MeshBuilder {
 public:
  MeshBuilder(const ObjGeometry& g, size_t mtl_materials, Scene& scene)
      : g_(g), mtl_materials_(mtl_materials), scene_(scene), remap_(g.vertices.size() / 3) {
    bad_normal_.resize(g.normals.size() / 3);
    for (size_t i = 0; i < bad_normal_.size(); ++i) {
      const Vec3f n(g.normals[3 * i], g.normals[3 * i + 1], g.normals[3 * i + 2]);
      bad_normal_[i] = !IsFinite(n) || !(Length(n) > 0);
      any_bad_normal_ |= bad_normal_[i];
    }
  }

  void Run() {
    for (const ObjShape& shape : g_.shapes) {
      TriangleMesh mesh = Build(shape);
      remap_.Clear();
      if (!mesh.indices.empty()) scene_.meshes.push_back(std::move(mesh));
    }
  }
  size_t degenerate() const { return degenerate_; }

 private:
  MaterialId MaterialOf(int32_t id) {
    if (id >= 0 && static_cast<size_t>(id) < mtl_materials_) return static_cast<MaterialId>(id);
    if (!default_material_) default_material_ = scene_.AddMaterial(DefaultMaterial());
    return *default_material_;
  }
  Vec3f Position(size_t corner) const {
    const size_t v = static_cast<size_t>(g_.corner_vertex[corner]);
    return Vec3f(g_.vertices[3 * v], g_.vertices[3 * v + 1], g_.vertices[3 * v + 2]);
  }
  void AddAttributes(size_t corner, TriangleMesh& mesh, const Vec3f* normal) {
    const size_t v = static_cast<size_t>(g_.corner_vertex[corner]);
    mesh.positions.push_back(Position(corner));
    if (normal) mesh.normals.push_back(*normal);
    if (!g_.colors.empty())  // display values, as MTL colours are
      mesh.colors.push_back(
          SrgbColorToLinear(RGB(g_.colors[3 * v], g_.colors[3 * v + 1], g_.colors[3 * v + 2])));
    if (textured_) {
      const size_t t = static_cast<size_t>(g_.corner_texcoord[corner]);
      mesh.texcoords.push_back(TexCoord{g_.texcoords[2 * t], g_.texcoords[2 * t + 1]});
    }
  }
  // The mesh vertex of a corner; `face_normal` stands in for a bad `vn`.
  uint32_t Vertex(size_t corner, bool smooth, const Vec3f& face_normal, TriangleMesh& mesh) {
    const int32_t n = g_.NormalOf(corner);
    const uint32_t next = static_cast<uint32_t>(mesh.positions.size());
    if (smooth && bad_normal_[static_cast<size_t>(n)]) {
      AddAttributes(corner, mesh, &face_normal);  // a vertex of this triangle alone
      return next;
    }
    const uint32_t normal_key = smooth ? static_cast<uint32_t>(n) : 0u;
    uint32_t key = normal_key;
    if (textured_) {  // (normal, texture coordinate) pairs, numbered as they come
      const uint64_t pair =
          (uint64_t{static_cast<uint32_t>(g_.corner_texcoord[corner])} << 32) | normal_key;
      key =
          attribute_ids_.emplace(pair, static_cast<uint32_t>(attribute_ids_.size())).first->second;
    }
    const auto [vertex, added] = remap_.Find(g_.corner_vertex[corner], key, next);
    if (added) {
      Vec3f normal;
      if (smooth) {
        const size_t k = static_cast<size_t>(n);
        normal = Normalize(Vec3f(g_.normals[3 * k], g_.normals[3 * k + 1], g_.normals[3 * k + 2]));
      }
      AddAttributes(corner, mesh, smooth ? &normal : nullptr);
    }
    return vertex;
  }
  bool EveryCorner(const ObjShape& shape, const std::vector<int32_t>& index) const {
    if (index.size() < shape.first_corner + shape.corner_count) return false;
    for (size_t c = shape.first_corner; c < shape.first_corner + shape.corner_count; ++c)
      if (index[c] < 0) return false;
    return true;
  }
  TriangleMesh Build(const ObjShape& shape);

  const ObjGeometry& g_;
  size_t mtl_materials_;
  Scene& scene_;
  VertexRemap remap_;
  std::vector<bool> bad_normal_;
  bool any_bad_normal_ = false;
  bool textured_ = false;  // every corner of the shape being built has a `vt`
  std::unordered_map<uint64_t, uint32_t> attribute_ids_;  // for textured shapes
  std::optional<MaterialId> default_material_;
  size_t degenerate_ = 0;
};

TriangleMesh MeshBuilder::Build(const ObjShape& shape) {
  TriangleMesh mesh;
  mesh.name = shape.name;
  const bool smooth = EveryCorner(shape, g_.corner_normal);
  textured_ = EveryCorner(shape, g_.corner_texcoord);
  const size_t triangles_at_most = shape.corner_count - 2 * shape.face_count;
  mesh.indices.reserve(3 * triangles_at_most);
  std::optional<MaterialId> first_material;
  std::vector<Vec3f> polygon;
  std::vector<uint32_t> triangles;
  size_t offset = shape.first_corner;
  for (size_t f = shape.first_face; f < shape.first_face + shape.face_count; ++f) {
    const size_t count = g_.face_size[f];
    const MaterialId material = MaterialOf(g_.MaterialOf(f));
    triangles.clear();
    if (count == 3) {
      triangles.insert(triangles.end(), {0, 1, 2});
    } else {
      polygon.clear();
      for (size_t k = 0; k < count; ++k) polygon.push_back(Position(offset + k));
      TriangulatePolygon(polygon.data(), count, &triangles);
    }
    for (size_t t = 0; t + 2 < triangles.size(); t += 3) {
      const size_t i0 = offset + triangles[t], i1 = offset + triangles[t + 1],
                   i2 = offset + triangles[t + 2];
      const Vec3f a = Position(i0), b = Position(i1), c = Position(i2);
      if (ZeroArea(a, b, c)) {
        ++degenerate_;
        continue;
      }
      const Vec3f face_normal = any_bad_normal_ ? Normalize(Cross(b - a, c - a)) : Vec3f();
      mesh.indices.insert(mesh.indices.end(), {Vertex(i0, smooth, face_normal, mesh),
                                               Vertex(i1, smooth, face_normal, mesh),
                                               Vertex(i2, smooth, face_normal, mesh)});
      // One material for the mesh until a second appears; then one per triangle.
      if (!first_material) first_material = material;
      if (mesh.face_materials.empty() && material != *first_material)
        mesh.face_materials.assign(mesh.indices.size() / 3 - 1, *first_material);
      if (!mesh.face_materials.empty()) mesh.face_materials.push_back(material);
    }
    offset += count;
  }
  if (first_material) mesh.material = *first_material;
  return mesh;
}

// What tinyobjloader read, checked, with the materials added to `scene`; throws
// InputError with file:line for what the plain reader declines.
class TinyObjImport {
 public:
  TinyObjImport(const std::string& path, const std::string& text, SceneFiles& files,
                ObjProblems& problems)
      : path_(path),
        text_(text),
        files_(files),
        problems_(problems),
        scan_(path, text, files, problems) {}

  ObjGeometry Run(Scene& scene) {
    scan_.Run();
    Load();
    AddMaterials(scene);
    const long bad_vertex = FirstBadVertex(attrib_.vertices);
    if (bad_vertex >= 0) {
      const float* v = &attrib_.vertices[3 * static_cast<size_t>(bad_vertex)];
      throw InputError(FileLoc{path_, scan_.LineOf("v", static_cast<size_t>(bad_vertex)), 0},
                       IsFinite(Vec3f(v[0], v[1], v[2]))
                           ? std::string("vertex lies") + kBeyondRange
                           : std::string("vertex has a non-finite coordinate"));
    }
    const long bad_color = FirstBadColor(attrib_.colors);
    if (bad_color >= 0)
      throw InputError(FileLoc{path_, scan_.LineOf("v", static_cast<size_t>(bad_color)), 0},
                       "vertex has a non-finite or too large colour");
    const long bad_normal = FirstBadNormal(attrib_.normals);
    if (bad_normal >= 0)
      problems_.Add("normal",
                    FileLoc{path_, scan_.LineOf("vn", static_cast<size_t>(bad_normal)), 0},
                    "normal is zero or not finite; the face's own normal is used there");
    return Geometry();
  }
  size_t short_faces() const { return scan_.short_faces(); }

 private:
  void Load();
  void AddMaterials(Scene& scene);
  int32_t TextureOf(const MtlInfo* info, const std::string& lib, const std::string& material,
                    const std::string& tiny_name, bool diffuse, int newmtl_line, Scene& scene);
  ObjGeometry Geometry();

  const std::string& path_;
  const std::string& text_;
  SceneFiles& files_;
  ObjProblems& problems_;
  ObjScanner scan_;
  tinyobj::attrib_t attrib_;
  std::vector<tinyobj::shape_t> shapes_;
  std::vector<tinyobj::material_t> materials_;
  std::vector<std::string> loaded_from_;  // the library of each material
  std::map<std::string, int32_t> texture_of_path_;
};

// The index in scene.textures of a material's map_Kd (`diffuse`) or map_d image, decoded
// on first use; -1 for none, or (with a warning) when the file does not exist.
int32_t TinyObjImport::TextureOf(const MtlInfo* info, const std::string& lib,
                                 const std::string& material, const std::string& tiny_name,
                                 bool diffuse, int newmtl_line, Scene& scene) {
  // Our scan's name runs to the end of the line; tinyobjloader's, after options, does not.
  std::string name = tiny_name;
  int line = newmtl_line;
  if (info) {
    const auto& names = diffuse ? info->map_kd : info->map_d;
    if (auto it = names.find(material); it != names.end()) std::tie(name, line) = it->second;
  }
  if (name.empty()) return -1;
  const std::string resolved = ResolveBeside(lib, name);
  if (auto it = texture_of_path_.find(resolved); it != texture_of_path_.end()) return it->second;
  const FileLoc loc{lib, line, 0};
  if (!files_.Has(resolved)) {
    problems_.Add("texture", loc,
                  std::string(diffuse ? "map_Kd " : "map_d ") + Quoted(name) + ": no such file; " +
                      (diffuse ? "the Kd colour is used" : "the surface is not cut out"));
    return texture_of_path_[resolved] = -1;
  }
  int64_t used = 0;
  for (const Texture& t : scene.textures) used += int64_t{t.width} * t.height;
  scene.textures.push_back(DecodeTexture(files_.Read(resolved, loc.ToString()), resolved,
                                         loc.ToString(), kMaxSceneTextureTexels - used));
  return texture_of_path_[resolved] = static_cast<int32_t>(scene.textures.size() - 1);
}

void TinyObjImport::Load() {
  const std::string& text = text_;
  std::string warn, err;
  // Skin weights (`vw`) are not used, and tinyobjloader converts their joint ids from
  // float to int unchecked (undefined behaviour for large ones): comment them out,
  // keeping every other byte, so that line numbers stay the same.
  // `usemtl` names have their inner blanks joined (see Joined), in place.
  std::string filtered = text;
  ForEachLine(text, [&](std::string_view s, int) {
    const size_t at = static_cast<size_t>(s.data() - text.data());
    if (IsCommand(s, "vw")) filtered[at] = '#';
    if (s.substr(0, 6) != "usemtl") return;
    const std::string_view name = RestOfLine(s.substr(6));
    const size_t from = static_cast<size_t>(name.data() - text.data());
    for (size_t i = from; i < from + name.size(); ++i) filtered[i] = Joined(filtered[i]);
  });
  SceneFilesMaterialReader reader(path_, files_);
  std::istringstream in(std::move(filtered));
  const bool ok = tinyobj::LoadObj(&attrib_, &shapes_, &materials_, &warn, &err, &in, &reader,
                                   /*triangulate=*/false, /*default_vcols_fallback=*/false);
  if (!ok) {
    while (!err.empty() && (err.back() == '\n' || err.back() == '.')) err.pop_back();
    throw InputError(FileLoc{path_, 0, 0}, err.empty() ? "cannot parse" : err);
  }
  loaded_from_ = reader.loaded_from();
}

// Materials, each checked and reported at its `newmtl` line.
void TinyObjImport::AddMaterials(Scene& scene) {
  std::set<std::string> names;
  for (size_t i = 0; i < materials_.size(); ++i) {
    tinyobj::material_t& src = materials_[i];
    src.name = Unjoined(src.name);
    const std::string lib = i < loaded_from_.size() ? loaded_from_[i] : path_;
    const MtlInfo* info = nullptr;
    for (const auto& l : scan_.libraries())
      if (l.path == lib) info = &l;
    int line = 0;
    if (info) {
      auto it = info->line_of.find(src.name);
      if (it != info->line_of.end()) line = it->second;
    }
    if (!Finite3(src.ambient) || !Finite3(src.diffuse) || !Finite3(src.specular) ||
        !Finite3(src.transmittance) || !std::isfinite(src.shininess) || !std::isfinite(src.ior) ||
        !std::isfinite(src.dissolve))
      throw InputError(FileLoc{lib, line, 0},
                       "material " + Quoted(src.name) + " has a non-finite value");
    const bool has_illum = info && info->has_illum.count(src.name) > 0;
    Material material = ToMaterial(src, has_illum);
    material.texture = TextureOf(info, lib, src.name, src.diffuse_texname, true, line, scene);
    material.cutout = TextureOf(info, lib, src.name, src.alpha_texname, false, line, scene);
    if (!material.pigment.color.IsFinite() || !std::isfinite(material.ambient) ||
        !std::isfinite(material.specular) || !material.reflection.IsFinite() ||
        !material.transmission.IsFinite())
      throw InputError(FileLoc{lib, line, 0},
                       "material " + Quoted(src.name) + " has a colour too large to decode");
    scene.AddMaterial(material);
    names.insert(src.name);
  }
  for (const auto& [name, line] : scan_.usemtl()) {
    if (names.count(name)) continue;
    const std::string why =
        scan_.names_library() ? "no such material" : "there is no material library";
    problems_.Add("usemtl", FileLoc{path_, line, 0},
                  "usemtl " + Quoted(name) + ": " + why + "; the default material is used");
  }
}

ObjGeometry TinyObjImport::Geometry() {
  ObjGeometry g;
  const size_t nv = attrib_.vertices.size() / 3, nn = attrib_.normals.size() / 3,
               nt = attrib_.texcoords.size() / 2;
  if (attrib_.colors.size() == attrib_.vertices.size()) g.colors = std::move(attrib_.colors);
  g.vertices = std::move(attrib_.vertices);
  g.normals = std::move(attrib_.normals);
  g.texcoords = std::move(attrib_.texcoords);
  const std::vector<uint32_t>& sizes = scan_.face_sizes();
  bool any_texcoord = false;
  for (const tinyobj::shape_t& shape : shapes_) {
    const tinyobj::mesh_t& sm = shape.mesh;
    // The true corner counts, from the scan: tinyobjloader keeps their low byte.
    const size_t first_face = g.face_size.size();
    size_t corners = 0;
    for (unsigned char n : sm.num_face_vertices) {
      const size_t f = g.face_size.size();
      if (f >= sizes.size() || (sizes[f] & 0xff) != n)
        throw InputError(FileLoc{path_, 0, 0},
                         "shape " + Quoted(shape.name) + ": inconsistent faces");
      g.face_size.push_back(sizes[f]);
      corners += sizes[f];
    }
    if (corners != sm.indices.size() || sm.material_ids.size() != sm.num_face_vertices.size())
      throw InputError(FileLoc{path_, 0, 0},
                       "shape " + Quoted(shape.name) + ": inconsistent faces");
    g.shapes.push_back(ObjShape{shape.name, first_face, sm.num_face_vertices.size(),
                                g.corner_vertex.size(), sm.indices.size()});
    for (const tinyobj::index_t& ix : sm.indices) {
      if (ix.vertex_index < 0 || static_cast<size_t>(ix.vertex_index) >= nv)
        throw InputError(FileLoc{path_, 0, 0},
                         "shape " + Quoted(shape.name) + ": vertex index out of range");
      if (ix.normal_index >= 0 && static_cast<size_t>(ix.normal_index) >= nn)
        throw InputError(FileLoc{path_, 0, 0},
                         "shape " + Quoted(shape.name) + ": normal index out of range");
      const bool has_texcoord =
          ix.texcoord_index >= 0 && static_cast<size_t>(ix.texcoord_index) < nt;
      any_texcoord |= has_texcoord;
      g.corner_vertex.push_back(ix.vertex_index);
      g.corner_normal.push_back(ix.normal_index < 0 ? -1 : ix.normal_index);
      g.corner_texcoord.push_back(has_texcoord ? ix.texcoord_index : -1);
    }
    g.face_material.insert(g.face_material.end(), sm.material_ids.begin(), sm.material_ids.end());
  }
  if (!any_texcoord) g.corner_texcoord.clear();
  return g;
}

// The text of a file that starts with a byte order mark, as UTF-8 without it (in
// `*converted`): some Windows tools write OBJ files in UTF-16. Other text is returned as it
// is. Line breaks, and so line numbers, are kept.
const std::string& WithoutByteOrderMark(const std::string& text, std::string* converted) {
  if (text.size() >= 3 && text.compare(0, 3, "\xEF\xBB\xBF") == 0) {
    *converted = text.substr(3);
    return *converted;
  }
  const bool big = text.size() >= 2 && text[0] == '\xFE' && text[1] == '\xFF';
  const bool little = text.size() >= 2 && text[0] == '\xFF' && text[1] == '\xFE';
  if (!big && !little) return text;
  converted->clear();
  converted->reserve(text.size() / 2);
  auto unit = [&](size_t i) -> uint32_t {
    const auto a = static_cast<unsigned char>(text[i]), b = static_cast<unsigned char>(text[i + 1]);
    return big ? (a << 8) | b : (b << 8) | a;
  };
  for (size_t i = 2; i + 1 < text.size(); i += 2) {
    uint32_t c = unit(i);
    if (c >= 0xD800 && c < 0xDC00 && i + 3 < text.size() && unit(i + 2) >= 0xDC00 &&
        unit(i + 2) < 0xE000) {
      c = 0x10000 + ((c - 0xD800) << 10) + (unit(i + 2) - 0xDC00);
      i += 2;
    }
    if (c < 0x80) {
      *converted += static_cast<char>(c);
    } else if (c < 0x800) {
      *converted += static_cast<char>(0xC0 | (c >> 6));
      *converted += static_cast<char>(0x80 | (c & 0x3F));
    } else if (c < 0x10000) {
      *converted += static_cast<char>(0xE0 | (c >> 12));
      *converted += static_cast<char>(0x80 | ((c >> 6) & 0x3F));
      *converted += static_cast<char>(0x80 | (c & 0x3F));
    } else {
      *converted += static_cast<char>(0xF0 | (c >> 18));
      *converted += static_cast<char>(0x80 | ((c >> 12) & 0x3F));
      *converted += static_cast<char>(0x80 | ((c >> 6) & 0x3F));
      *converted += static_cast<char>(0x80 | (c & 0x3F));
    }
  }
  return *converted;
}

// The plain reader's geometry when the file is plain and passes every check the
// tinyobjloader path makes; otherwise nothing, and that path reads it (and reports).
std::optional<ObjGeometry> ReadPlainObj(const std::string& path, const std::string& text) {
  const std::string title = "loading " + std::filesystem::path(path).filename().string();
  LoadProgress* progress = LoadProgress::Active();
  if (progress) progress->Stage(title, text.size());
  std::optional<ObjGeometry> g = ParsePlainObj(text, LoadProgress::Reporter());
  if (g && (FirstBadVertex(g->vertices) >= 0 || FirstBadColor(g->colors) >= 0 ||
            FirstBadNormal(g->normals) >= 0))
    g.reset();
  if (!g && progress) progress->Stage(title + " (with tinyobjloader)");
  return g;
}

}  // namespace

Scene ImportObj(const std::string& path, SceneFiles& files, const ImportOptions& options) {
  Scene scene;
  scene.name = path;
  size_t short_faces = 0;
  ObjProblems problems(options, options.strict || files.strict());
  std::string converted;
  const std::string& text = WithoutByteOrderMark(files.Read(path), &converted);
  std::optional<ObjGeometry> geometry = ReadPlainObj(path, text);
  if (!geometry) {
    TinyObjImport import(path, text, files, problems);
    geometry = import.Run(scene);
    short_faces = import.short_faces();
  }
  MeshBuilder builder(*geometry, scene.materials.size(), scene);
  builder.Run();
  geometry.reset();
  problems.Report();
  const size_t degenerate = builder.degenerate();
  if (degenerate > 0)
    Warn(options, path + ": skipped " + std::to_string(degenerate) + " triangle" +
                      (degenerate == 1 ? "" : "s") + " of zero area");
  if (short_faces > 0)
    Warn(options, path + ": skipped " + std::to_string(short_faces) + " face" +
                      (short_faces == 1 ? "" : "s") + " of fewer than 3 corners");
  if (scene.materials.empty() && !scene.meshes.empty()) scene.AddMaterial(DefaultMaterial());
  return scene;
}

namespace {

// Where a camera looking along -`view` (unit) sees `points` centred, their projection
// spanning `fill` of the height of a square frame of vertical field `fov_degrees` in its
// larger dimension: the perspective extents of the points, not of their bounding sphere.
struct Framing {
  Vec3f look_at;
  float distance;
};

class FramingSearch {
 public:
  FramingSearch(std::vector<Vec3f> points, const Vec3f& view)
      : points_(std::move(points)), view_(view) {
    right_ = Normalize(Cross(std::abs(view.y) < 0.99f ? Vec3f(0, 1, 0) : Vec3f(1, 0, 0), view));
    up_ = Cross(view, right_);
  }

  Framing Run(Vec3f center, float radius, float fov_degrees, float fill) {
    const double target = fill * 2 * std::tan(Radians(0.5f * fov_degrees));
    double distance = radius;
    for (int round = 0; round < 3; ++round) {
      // The nearest the eye may come: every point in front of it.
      double nearest = 0;
      for (const Vec3f& p : points_)
        nearest = std::max(nearest, static_cast<double>(Dot(p - center, view_)));
      double lo = nearest + 1e-6 * radius, hi = nearest + 1e4 * radius;
      for (int step = 0; step < 32; ++step) {  // the span shrinks as the eye backs away
        const double mid = 0.5 * (lo + hi);
        (Project(center, mid).Span() > target ? lo : hi) = mid;
      }
      distance = hi;
      // Centre the projection: move the look-at point across the view by its offset, at
      // the distance of the centre.
      const Box e = Project(center, distance);
      center = center + right_ * static_cast<float>(0.5 * (e.lo_x + e.hi_x) * distance) +
               up_ * static_cast<float>(0.5 * (e.lo_y + e.hi_y) * distance);
    }
    return Framing{center, static_cast<float>(distance)};
  }

 private:
  struct Box {
    double lo_x = INFINITY, hi_x = -INFINITY, lo_y = INFINITY, hi_y = -INFINITY;
    double Span() const { return std::max(hi_x - lo_x, hi_y - lo_y); }
  };
  // The tangents of the points' directions across the view, seen from center + view * d.
  Box Project(const Vec3f& center, double d) const {
    Box b;
    for (const Vec3f& p : points_) {
      const Vec3f rel = p - center;
      const double depth = d - Dot(rel, view_);
      const double x = Dot(rel, right_) / depth, y = Dot(rel, up_) / depth;
      b.lo_x = std::min(b.lo_x, x);
      b.hi_x = std::max(b.hi_x, x);
      b.lo_y = std::min(b.lo_y, y);
      b.hi_y = std::max(b.hi_y, y);
    }
    return b;
  }

  std::vector<Vec3f> points_;
  Vec3f view_, right_, up_;
};

// At most this many vertices stand for a mesh's silhouette when framing it (every k-th):
// the search projects each some 100 times, and must stay a small part of a big load.
constexpr size_t kFramingPoints = 1 << 13;

std::vector<Vec3f> FramingPoints(const Scene& scene) {
  size_t total = 0;
  for (const TriangleMesh& m : scene.meshes) total += m.positions.size();
  const size_t stride = std::max<size_t>(1, total / kFramingPoints);
  std::vector<Vec3f> points;
  size_t k = 0;
  for (const TriangleMesh& m : scene.meshes)
    for (const Vec3f& p : m.positions)
      if (k++ % stride == 0) points.push_back(p);
  return points;
}

}  // namespace

Scene LoadObjScene(const std::string& path, SceneFiles& files) {
  Scene scene = ImportObj(path, files);
  // OBJ has no camera or lights: look at the model from the front (+z, y up, as OBJ
  // modellers do) a little from the right and above, centred and filling 80 % of a square
  // frame, with a light beside the eye.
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
  Framing framing{center, radius / std::sin(Radians(0.5f * c.fov_degrees)) * 1.05f};
  if (!b.Empty() && Length(b.Diagonal()) > 0)
    framing = FramingSearch(FramingPoints(scene), dir).Run(center, radius, c.fov_degrees, 0.8f);
  c.look_at = framing.look_at;
  c.eye = framing.look_at + dir * framing.distance;
  scene.lights = {Light{
      framing.look_at + Normalize(Vec3f(-0.5f, 1.0f, 0.8f)) * (2 * framing.distance), RGB(1)}};
  scene.background = RGB(0.1f, 0.1f, 0.12f);
  scene.ambient = RGB(1);
  std::fprintf(stderr,
               "warning: %s: OBJ has no camera or lights; using a camera framing it and one "
               "white light\n",
               path.c_str());
  return scene;
}

}  // namespace rowtrace
