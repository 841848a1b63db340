// Eric Haines' Neutral File Format, as written by the Standard Procedural Databases.
// The file is read as a stream of whitespace-separated tokens, so any line layout works;
// `#` starts a comment that runs to the end of its line. See docs/scene-format.md.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <string_view>
#include <tuple>

#include "core/color.h"
#include "core/error.h"
#include "scene/load_scene.h"
#include "scene/mesh_import.h"
#include "scene/polygon_triangulation.h"

namespace rowtrace {

namespace {

constexpr int kMaxResolution = 32768;

bool IsSpace(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v';
}

struct Token {
  std::string_view text;
  int line = 0;
  int column = 0;
};

class Tokenizer {
 public:
  Tokenizer(const std::string& file, const std::string& text) : file_(file), text_(text) {}

  // The next token, or nullopt at the end of the file.
  std::optional<Token> Next() {
    SkipSpaceAndComments();
    if (pos_ >= text_.size()) return std::nullopt;
    Token t;
    t.line = line_;
    t.column = static_cast<int>(pos_ - line_start_) + 1;
    const size_t start = pos_;
    while (pos_ < text_.size() && !IsSpace(text_[pos_])) ++pos_;
    t.text = std::string_view(text_).substr(start, pos_ - start);
    return t;
  }

  // Whether the next token parses as a number, without consuming it.
  bool NextIsNumber() {
    const size_t pos = pos_, line_start = line_start_;
    const int line = line_;
    const auto t = Next();
    pos_ = pos;
    line_start_ = line_start;
    line_ = line;
    return t && ParseDouble(t->text).has_value();
  }

  size_t RemainingBytes() const { return text_.size() - std::min(pos_, text_.size()); }

  FileLoc Loc(const Token& t) const { return FileLoc{file_, t.line, t.column}; }
  FileLoc EndLoc() const { return FileLoc{file_, line_, static_cast<int>(pos_ - line_start_) + 1}; }

  [[noreturn]] void Fail(const Token& t, const std::string& message) const {
    throw InputError(Loc(t), message);
  }

  // A finite number that fits a float; `what` names it in messages, `where` (if given)
  // receives its token.
  float Number(const char* what, Token* where = nullptr) {
    const auto t = Next();
    if (!t) throw InputError(EndLoc(), std::string("unexpected end of file: expected ") + what);
    if (where) *where = *t;
    const auto v = ParseDouble(t->text);
    if (!v) Fail(*t, std::string("expected a number (") + what + "), got " + Quoted(t->text));
    if (!std::isfinite(*v)) Fail(*t, std::string(what) + " is not finite: " + Quoted(t->text));
    if (std::abs(*v) > std::numeric_limits<float>::max())
      Fail(*t, std::string(what) + " is too large for a float: " + Quoted(t->text));
    return static_cast<float>(*v);
  }

  Vec3f Vector(const char* what) {
    const float x = Number(what);
    const float y = Number(what);
    const float z = Number(what);
    return {x, y, z};
  }

  // A position, held to the range of coordinates rowtrace renders.
  Vec3f Point(const char* what) {
    float v[3];
    for (float& c : v) {
      Token t;
      c = Number(what, &t);
      if (!(std::abs(c) <= kMaxCoordinate)) Fail(t, std::string(what) + " lies" + kBeyondRange);
    }
    return {v[0], v[1], v[2]};
  }

  // A colour as NFF writes it: sRGB display values, what the screen shows (the format has
  // no notion of gamma), decoded to the linear values shading works in. `what` is the
  // colour's name in messages ("background", ...).
  RGB Colour(const std::string& what) {
    float linear[3];
    const char* channels[] = {" red", " green", " blue"};
    for (int i = 0; i < 3; ++i) {
      const std::string name = what + channels[i];
      Token t;
      linear[i] = SrgbToLinearExtended(Number(name.c_str(), &t));
      if (!std::isfinite(linear[i]))
        Fail(t, name + " is too large for a colour: " + Quoted(t.text));
    }
    return {linear[0], linear[1], linear[2]};
  }

  long long Integer(const char* what, Token* where) {
    const auto t = Next();
    if (!t) throw InputError(EndLoc(), std::string("unexpected end of file: expected ") + what);
    *where = *t;
    std::string_view s = t->text;
    if (!s.empty() && s[0] == '+') s.remove_prefix(1);
    long long v = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec == std::errc::result_out_of_range) Fail(*t, std::string(what) + " is out of range");
    if (ec != std::errc() || end != s.data() + s.size())
      Fail(*t, std::string("expected an integer (") + what + "), got " + Quoted(t->text));
    return v;
  }

  // The keyword `word`, or an error saying what was expected.
  Token Expect(std::string_view word, const char* context) {
    const auto t = Next();
    if (!t)
      throw InputError(
          EndLoc(), "unexpected end of file: expected '" + std::string(word) + "' in " + context);
    if (t->text != word)
      Fail(*t, "expected '" + std::string(word) + "' in " + context + ", got " + Quoted(t->text));
    return *t;
  }

  static std::optional<double> ParseDouble(std::string_view s) {
    if (!s.empty() && s[0] == '+') s.remove_prefix(1);
    if (s.empty() || s[0] == '+' || s[0] == '#') return std::nullopt;
    double v = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (end != s.data() + s.size()) return std::nullopt;
    if (ec == std::errc::result_out_of_range) {
      // from_chars leaves the value alone here; strtod tells overflow (reported as not
      // finite) from underflow (harmless: about zero).
      const std::string copy(s);
      return std::strtod(copy.c_str(), nullptr);
    }
    if (ec != std::errc()) return std::nullopt;
    return v;
  }

 private:
  void SkipSpaceAndComments() {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == '\n') {
        ++pos_;
        ++line_;
        line_start_ = pos_;
      } else if (IsSpace(c)) {
        ++pos_;
      } else if (c == '#') {
        while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
      } else {
        return;
      }
    }
  }

  const std::string& file_;
  const std::string& text_;
  size_t pos_ = 0;
  size_t line_start_ = 0;
  int line_ = 1;
};

// NFF's `f`: colour (decoded to linear), Kd, Ks, Shine, T, index of refraction. Only the
// colour is a display value; the others are weights and stay as written.
struct Fill {
  float r, g, b, kd, ks, shine, t, ior;
  auto Key() const { return std::tie(r, g, b, kd, ks, shine, t, ior); }
  bool operator<(const Fill& o) const { return Key() < o.Key(); }
};

Material ToMaterial(const Fill& f, const std::string& name) {
  Material m;
  m.name = name;
  m.pigment.color = RGB(f.r, f.g, f.b);
  m.ambient = 0;
  m.diffuse = f.kd;
  m.specular = f.ks;
  m.shininess = f.shine;
  m.reflection = RGB(f.ks);
  m.transmission = RGB(f.t);
  m.ior = f.ior;
  m.fresnel = false;
  return m;
}

class NffParser {
 public:
  NffParser(const std::string& path, const std::string& text, const ImportOptions& options)
      : path_(path), in_(path_, text), options_(options) {}

  // The scene; `*has_view` says whether the file had a `v`.
  Scene Parse(bool* has_view) {
    scene_.name = path_;
    scene_.ambient = RGB(0);
    scene_.max_depth = 5;
    while (const auto t = in_.Next()) {
      const std::string_view k = t->text;
      if (k == "v") {
        View(*t);
      } else if (k == "b") {
        scene_.background = in_.Colour("background");
      } else if (k == "l") {
        ReadLight();
      } else if (k == "f") {
        FillColour(*t);
      } else if (k == "c") {
        ConeOrCylinder(*t);
      } else if (k == "s") {
        SphereEntity(*t);
      } else if (k == "p") {
        Polygon(*t, false);
      } else if (k == "pp") {
        Polygon(*t, true);
      } else {
        in_.Fail(*t,
                 "unknown NFF keyword " + Quoted(k) + " (known: v b l f c s p pp, and # comments)");
      }
    }
    // Lights without a colour share a total intensity: each gets 1/sqrt(n), as SPD's own
    // conversions to other renderers do.
    const float intensity =
        1.0f / std::sqrt(static_cast<float>(std::max<size_t>(1, lights_.size())));
    for (const auto& [light, has_colour] : lights_) {
      Light l = light;
      if (!has_colour) l.color = RGB(intensity);
      scene_.lights.push_back(l);
    }
    for (auto& mesh : meshes_) scene_.meshes.push_back(std::move(mesh));
    if (degenerate_ > 0)
      Warn(FileLoc{path_, first_degenerate_line_, 0}.ToString() + ": skipped " +
           std::to_string(degenerate_) + " polygon" + (degenerate_ == 1 ? "" : "s") +
           " of zero area (this is the first)");
    *has_view = view_line_ > 0;
    return std::move(scene_);
  }

 private:
  void Warn(const std::string& message) {
    if (options_.warnings) {
      options_.warnings->push_back(message);
    } else {
      std::fprintf(stderr, "warning: %s\n", message.c_str());
    }
  }

  void View(const Token& v) {
    if (view_line_)
      in_.Fail(v, "a second view ('v'); the first is at line " + std::to_string(view_line_));
    view_line_ = v.line;
    Camera& c = scene_.camera;
    in_.Expect("from", "the view");
    c.eye = in_.Point("view 'from'");
    in_.Expect("at", "the view");
    c.look_at = in_.Point("view 'at'");
    const Token up = in_.Expect("up", "the view");
    c.up = in_.Vector("view 'up'");
    const Token angle = in_.Expect("angle", "the view");
    c.fov_degrees = in_.Number("view angle");
    const Token hither = in_.Expect("hither", "the view");
    const float hither_value = in_.Number("view hither");
    in_.Expect("resolution", "the view");
    Token wt, ht;
    const long long w = in_.Integer("resolution width", &wt);
    const long long h = in_.Integer("resolution height", &ht);
    if (Length(c.look_at - c.eye) <= 0) in_.Fail(v, "view 'from' and 'at' are the same point");
    if (!(Length(Cross(c.look_at - c.eye, c.up)) > 0))
      in_.Fail(up, "view 'up' is zero or parallel to the direction from 'from' to 'at'");
    if (!(c.fov_degrees > 0 && c.fov_degrees < 180))
      in_.Fail(angle, "view angle must be in (0, 180) degrees");
    if (hither_value < 0) in_.Fail(hither, "view hither must not be negative");
    if (w < 1 || w > kMaxResolution)
      in_.Fail(wt, "resolution width must be 1 to " + std::to_string(kMaxResolution));
    if (h < 1 || h > kMaxResolution)
      in_.Fail(ht, "resolution height must be 1 to " + std::to_string(kMaxResolution));
    c.fov_between_pixel_centres = true;
    c.left_handed = false;
    scene_.width = static_cast<int>(w);
    scene_.height = static_cast<int>(h);
  }

  void ReadLight() {
    Light l;
    l.position = in_.Point("light position");
    bool has_colour = false;
    if (in_.NextIsNumber()) {
      l.color = in_.Colour("light");
      has_colour = true;
    }
    lights_.emplace_back(l, has_colour);
  }

  void FillColour(const Token& f) {
    Fill fill{};
    const RGB colour = in_.Colour("fill");
    fill.r = colour.r;
    fill.g = colour.g;
    fill.b = colour.b;
    fill.kd = in_.Number("fill Kd");
    fill.ks = in_.Number("fill Ks");
    fill.shine = in_.Number("fill Shine");
    fill.t = in_.Number("fill T");
    fill.ior = in_.Number("fill index of refraction");
    // SPD writes an index of 0 for opaque surfaces, where it does not matter.
    if (fill.t == 0 && !(fill.ior > 0)) fill.ior = 1;
    if (!(fill.ior > 0))
      in_.Fail(f, "fill index of refraction must be positive for a transparent fill");
    // Identical fills share one material, so that the polygons using them share a mesh.
    auto it = fills_.find(fill);
    if (it == fills_.end()) {
      const MaterialId id = scene_.AddMaterial(ToMaterial(fill, "f@" + std::to_string(f.line)));
      it = fills_.emplace(fill, id).first;
    }
    material_ = it->second;
  }

  MaterialId CurrentMaterial(const Token& object) {
    if (!material_) {
      Warn(in_.Loc(object).ToString() +
           ": object before any fill colour ('f'); using white, Kd 1, for it and what follows");
      material_ = scene_.AddMaterial(ToMaterial(Fill{1, 1, 1, 1, 0, 1, 0, 1}, "default"));
    }
    return *material_;
  }

  void ConeOrCylinder(const Token& c) {
    Cone cone;
    cone.base = in_.Point("cone base");
    cone.base_radius = in_.Number("cone base radius");
    cone.apex = in_.Point("cone apex");
    cone.apex_radius = in_.Number("cone apex radius");
    const float rb = cone.base_radius, ra = cone.apex_radius;
    if ((rb < 0 && ra > 0) || (rb > 0 && ra < 0))
      in_.Fail(c, "cone radii must not have opposite signs (negative for both means inside only)");
    if (rb == 0 && ra == 0) in_.Fail(c, "cone radii are both zero");
    if (!(Length(cone.apex - cone.base) > 0)) in_.Fail(c, "cone base and apex are the same point");
    cone.inside_only = rb < 0 || ra < 0;
    cone.base_radius = std::abs(rb);
    cone.apex_radius = std::abs(ra);
    const std::string flat = ConeTooFlat(cone.base, cone.apex, cone.base_radius, cone.apex_radius);
    if (!flat.empty()) in_.Fail(c, "cone: " + flat);
    cone.material = CurrentMaterial(c);
    scene_.cones.push_back(cone);
  }

  void SphereEntity(const Token& s) {
    Sphere sphere;
    sphere.center = in_.Point("sphere centre");
    const float r = in_.Number("sphere radius");
    if (r == 0) in_.Fail(s, "sphere radius is zero");
    sphere.radius = std::abs(r);
    if (!BallWithinRange(sphere.center, sphere.radius))
      in_.Fail(s, std::string("sphere reaches") + kBeyondRange);
    sphere.inside_only = r < 0;
    sphere.material = CurrentMaterial(s);
    scene_.spheres.push_back(sphere);
  }

  TriangleMesh& MeshFor(MaterialId material, bool smooth) {
    auto it = mesh_of_.find({material, smooth});
    if (it == mesh_of_.end()) {
      TriangleMesh m;
      m.name = std::string(smooth ? "patches " : "polygons ") + scene_.materials[material].name;
      m.material = material;
      meshes_.push_back(std::move(m));
      it = mesh_of_.emplace(std::make_pair(material, smooth), meshes_.size() - 1).first;
    }
    return meshes_[it->second];
  }

  void Polygon(const Token& p, bool smooth) {
    const char* what = smooth ? "patch vertex count" : "polygon vertex count";
    Token count_token;
    const long long n = in_.Integer(what, &count_token);
    if (n < 3)
      in_.Fail(count_token, std::string(smooth ? "patch" : "polygon") +
                                " needs at least 3 vertices, got " + std::to_string(n));
    // Each vertex takes at least 3 (or 6) numbers of one byte and a separator each: a count
    // the rest of the file cannot hold is refused before anything is allocated.
    const size_t min_bytes = smooth ? 12 : 6;
    if (static_cast<unsigned long long>(n) > (in_.RemainingBytes() + 1) / min_bytes)
      in_.Fail(count_token, std::string(smooth ? "patch" : "polygon") + " claims " +
                                std::to_string(n) + " vertices, more than the " +
                                std::to_string(in_.RemainingBytes()) +
                                " bytes left in the file can hold");
    const auto count = static_cast<size_t>(n);
    scratch_positions_.clear();
    scratch_normals_.clear();
    scratch_positions_.reserve(count);
    for (size_t i = 0; i < count; ++i) {
      scratch_positions_.push_back(in_.Point(smooth ? "patch vertex" : "polygon vertex"));
      if (smooth) {
        const auto before = in_.EndLoc();
        const Vec3f normal = in_.Vector("patch vertex normal");
        if (!(Length(normal) > 0)) throw InputError(before, "patch vertex normal has zero length");
        scratch_normals_.push_back(Normalize(normal));
      }
    }
    // Fan triangulation (the polygon is convex by the spec), keeping the vertex order, so
    // each triangle's winding is the polygon's. Triangles of zero area are left out; a
    // polygon with nothing left is counted and reported once.
    const MaterialId material = CurrentMaterial(p);
    bool any = false;
    TriangleMesh* mesh = nullptr;
    uint32_t base = 0;
    for (size_t i = 1; i + 1 < count; ++i) {
      if (ZeroArea(scratch_positions_[0], scratch_positions_[i], scratch_positions_[i + 1]))
        continue;
      if (!mesh) {
        mesh = &MeshFor(material, smooth);
        base = static_cast<uint32_t>(mesh->positions.size());
        mesh->positions.insert(mesh->positions.end(), scratch_positions_.begin(),
                               scratch_positions_.end());
        if (smooth)
          mesh->normals.insert(mesh->normals.end(), scratch_normals_.begin(),
                               scratch_normals_.end());
      }
      mesh->indices.insert(mesh->indices.end(), {base, base + static_cast<uint32_t>(i),
                                                 base + static_cast<uint32_t>(i + 1)});
      any = true;
    }
    if (!any) {
      if (degenerate_++ == 0) first_degenerate_line_ = p.line;
    }
  }

  std::string path_;
  Tokenizer in_;
  ImportOptions options_;
  Scene scene_;
  int view_line_ = 0;
  std::vector<std::pair<Light, bool>> lights_;  // with "has its own colour"
  std::map<Fill, MaterialId> fills_;
  std::optional<MaterialId> material_;
  std::vector<TriangleMesh> meshes_;
  std::map<std::pair<MaterialId, bool>, size_t> mesh_of_;
  std::vector<Vec3f> scratch_positions_, scratch_normals_;
  size_t degenerate_ = 0;
  int first_degenerate_line_ = 0;
};

}  // namespace

Scene ImportNff(const std::string& path, SceneFiles& files, const ImportOptions& options) {
  const std::string& text = files.Read(path);
  bool has_view = false;
  return NffParser(path, text, options).Parse(&has_view);
}

Scene LoadNffScene(const std::string& path, SceneFiles& files) {
  // A file placed inside a JSON scene may leave the view out; one rendered alone may not.
  const std::string& text = files.Read(path);
  bool has_view = false;
  // Said once the file is known to be good: a refused file gets its one error line alone.
  std::vector<std::string> warnings;
  ImportOptions options;
  options.warnings = &warnings;
  Scene scene = NffParser(path, text, options).Parse(&has_view);
  if (!has_view) throw InputError(FileLoc{path, 0, 0}, "no view ('v') in the file");
  for (const std::string& w : warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  return scene;
}

}  // namespace rowtrace
