// Tachyon's scene language (.dat), as Tachyon 0.99 reads it, VMD's and Jmol's exports among
// its writers: keywords case-insensitive and separated by blanks, `#` comments between
// statements, INCLUDE, textures by definition or inline, and every object, light and
// setting of its manual but SCALARVOL (docs/scene-format.md, "Tachyon"). A big file's
// spheres and cylinders are read on all cores, ahead of the statement-by-statement reading,
// which takes each chunk's objects where it finds the chunk begins a statement.
// Where Tachyon shrugs at a mistake (a word where a number belongs, a count that runs out)
// this reader stops at the file and line; a scene Tachyon renders, it renders.
#include <sched.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <thread>
#include <unordered_map>
#include <vector>

#include "core/error.h"
#include "core/memory.h"
#include "core/numbers.h"
#include "core/text.h"
#include "scene/load_scene.h"
#include "scene/polygon_triangulation.h"
#include "scene/texture.h"

namespace rowtrace {
namespace {

constexpr double kTachyonPi = 3.1415926;  // Tachyon's own, in degrees to radians
// Vertices, triangles and points a statement may count: more than any file of 4 GiB holds.
constexpr int kMaxVertices = 1 << 28;
// A clip group's planes: a count past this is a typo, and is named as one.
constexpr int kMaxClipPlanes = 1 << 16;

// C's isspace in the "C" locale, as a table: the lexer asks it of every byte.
constexpr std::array<bool, 256> kSpaces = [] {
  std::array<bool, 256> t{};
  for (unsigned char c : {' ', '\t', '\n', '\r', '\f', '\v'}) t[c] = true;
  return t;
}();

bool IsSpace(char c) { return kSpaces[static_cast<unsigned char>(c)]; }

char Upper(char c) { return c >= 'a' && c <= 'z' ? static_cast<char>(c - 'a' + 'A') : c; }

// Whether `token` is `keyword` (written in capitals) in any case.
bool Is(std::string_view token, std::string_view keyword) {
  if (token.size() != keyword.size()) return false;
  for (size_t i = 0; i < token.size(); ++i)
    if (Upper(token[i]) != keyword[i]) return false;
  return true;
}

std::string UpperCase(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = Upper(c);
  return out;
}

struct Token {
  std::string_view text;
  int line = 0, column = 0;
};

// What a token is, for messages: "the sphere", or "the sphere's center" (a keyword's
// value). The words are joined only when a message is made: files hold millions of values.
struct What {
  What(const char* what) : what(what) {}  // NOLINT: a plain phrase converts
  What(const char* what, std::string_view key) : what(what), key(key) {}
  std::string Text() const {
    std::string text(what);
    if (key.empty()) return text;
    text += "'s ";
    for (char c : key) text.push_back(c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c);
    return text;
  }
  const char* what;
  std::string_view key;
};

// Blank-separated tokens of one file, with their lines and columns.
class Lexer {
 public:
  Lexer(std::string path, std::string_view text, size_t start = 0)
      : path_(std::move(path)), text_(text), pos_(start), line_start_(start) {}

  const std::string& path() const { return path_; }
  bool AtEnd() {
    SkipBlanks();
    return pos_ >= text_.size();
  }
  Token Next(What what) {
    SkipBlanks();
    if (pos_ >= text_.size())
      throw InputError(EndLoc(), "the file ends where " + what.Text() + " should be");
    Token t;
    t.line = line_;
    t.column = static_cast<int>(pos_ - line_start_) + 1;
    const size_t start = pos_;
    const char* const text = text_.data();
    const size_t size = text_.size();
    size_t pos = pos_;
    while (pos < size && !IsSpace(text[pos])) ++pos;
    pos_ = pos;
    t.text = text_.substr(start, pos_ - start);
    return t;
  }
  // Where the next token begins (the end of the text, if none does).
  size_t Position() {
    SkipBlanks();
    return pos_;
  }
  // Goes on at `to`, ahead, counting the lines passed.
  void JumpTo(size_t to) {
    const char* const from = text_.data() + pos_;
    const char* const end = text_.data() + to;
    const auto lines = std::count(from, end, '\n');
    if (lines > 0) {
      line_ += static_cast<int>(lines);
      line_start_ = static_cast<size_t>(static_cast<const char*>(memrchr(from, '\n', end - from)) -
                                        text_.data() + 1);
    }
    pos_ = to;
  }
  // The rest of the line after a `#`.
  void SkipLine() {
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
  }
  FileLoc Loc(const Token& t) const { return FileLoc{path_, t.line, t.column}; }
  FileLoc EndLoc() const { return FileLoc{path_, line_, static_cast<int>(pos_ - line_start_) + 1}; }
  [[noreturn]] void Fail(const Token& t, const std::string& message) const {
    throw InputError(Loc(t), message);
  }

  // The keyword that must come next; `what` says what it begins or belongs to.
  Token Expect(std::string_view keyword, const char* what) {
    const Token t = Next(what);
    if (!Is(t.text, keyword))
      Fail(t,
           std::string(what) + ": expected " + std::string(keyword) + ", found " + Quoted(t.text));
    return t;
  }
  float Number(What what) {
    const Token t = Next(what);
    float v;
    if (!ParseFloat(t.text, &v)) {
      double d;
      if (ParseDouble(t.text, &d))
        Fail(t, what.Text() + " is too large for a float: " + Quoted(t.text));
      Fail(t, what.Text() + ": expected a number, found " + Quoted(t.text));
    }
    return v;
  }
  int Int(const char* what, int lo, int hi) {
    const Token t = Next(what);
    int v;
    if (!ParseInt(t.text, &v))
      Fail(t, std::string(what) + ": expected a whole number, found " + Quoted(t.text));
    if (v < lo || v > hi)
      Fail(t, std::string(what) + " must be from " + std::to_string(lo) + " to " +
                  std::to_string(hi) + ", not " + std::to_string(v));
    return v;
  }
  Vec3f Vector(What what) {
    const float x = Number(what), y = Number(what), z = Number(what);
    return {x, y, z};
  }
  // A position held to the coordinates rowtrace renders; the error names its first number.
  Vec3f Point(What what) {
    SkipBlanks();
    const Token at{std::string_view(), line_, static_cast<int>(pos_ - line_start_) + 1};
    const Vec3f p = Vector(what);
    if (!WithinCoordinateRange(p)) Fail(at, what.Text() + " lies" + kBeyondRange);
    return p;
  }
  RGB Color(What what) {
    const float r = Number(what), g = Number(what), b = Number(what);
    return RGB(r, g, b);
  }
  // The keyword, then a number, named in messages as "the sphere's center".
  float Keyed(std::string_view keyword, const char* what) {
    Expect(keyword, what);
    return Number(What(what, keyword));
  }
  Vec3f KeyedPoint(std::string_view keyword, const char* what) {
    Expect(keyword, what);
    return Point(What(what, keyword));
  }
  Vec3f KeyedVector(std::string_view keyword, const char* what) {
    Expect(keyword, what);
    return Vector(What(what, keyword));
  }

 private:
  void SkipBlanks() {
    const char* const text = text_.data();
    const size_t size = text_.size();
    size_t pos = pos_;
    while (pos < size && IsSpace(text[pos])) {
      if (text[pos] == '\n') {
        ++line_;
        line_start_ = pos + 1;
      }
      ++pos;
    }
    pos_ = pos;
  }

  std::string path_;
  std::string_view text_;
  size_t pos_ = 0, line_start_ = 0;
  int line_ = 1;
};

// A texture body's parameters, the key by which equal inline textures share a material.
struct TextureBody {
  float ambient = 0.1f, diffuse = 0.9f, specular = 0, opacity = 1;
  bool raster3d = false;
  float outline = 0, outline_width = 0;
  float phong = 0, phong_size = 100;
  bool metal = false;
  RGB color{1, 1, 1};
  ProceduralTexture procedural;

  auto Key() const {
    const ProceduralTexture& p = procedural;
    return std::make_tuple(
        ambient, diffuse, specular, opacity, raster3d, outline, outline_width, phong, phong_size,
        metal, color.r, color.g, color.b, static_cast<int>(p.function), p.image,
        std::array<float, 18>{p.center.x, p.center.y, p.center.z, p.rotate.x, p.rotate.y,
                              p.rotate.z, p.scale.x, p.scale.y, p.scale.z, p.uaxis.x, p.uaxis.y,
                              p.uaxis.z, p.vaxis.x, p.vaxis.y, p.vaxis.z, p.waxis.x, p.waxis.y,
                              p.waxis.z});
  }
};

// Which of a material's triangles share a mesh: the flat, the smooth (vertex normals) and
// those with vertex colours too.
enum class TriangleKind { kFlat, kSmooth, kColored };

class TachyonReader {
 public:
  TachyonReader(const std::string& path, SceneFiles& files, size_t chunk_bytes)
      : path_(path), files_(files), chunk_bytes_(chunk_bytes ? chunk_bytes : kReadAheadChunk) {}
  ~TachyonReader() { StopReadAhead(); }

  Scene Load() {
    scene_.name = std::filesystem::path(path_).stem().string();
    scene_.shading = ShadingModel::kTachyon;
    scene_.background = RGB(0);
    scene_.ambient = RGB(1);
    scene_.max_depth = 6;
    scene_.width = scene_.height = 512;
    // Tachyon's camera before any CAMERA: at the origin, looking down +z.
    Camera& c = scene_.camera;
    c.projection = Projection::kPerspective;
    c.eye = Vec3f(0, 0, 0);
    c.look_at = Vec3f(0, 0, 1);
    c.up = Vec3f(0, 1, 0);
    const std::string& text = files_.Read(path_);
    Lexer lex(path_, text);
    ReadHeader(lex);
    include_stack_.push_back(Canonical(path_));
    StartReadAhead(text, lex.Position());
    ReadStatements(lex, /*top=*/true);
    StopReadAhead();
    Finish();
    return std::move(scene_);
  }

 private:
  // ---- the file's frame ----

  void ReadHeader(Lexer& lex) {
    for (;;) {
      const Token t = lex.Next("BEGIN_SCENE");
      if (t.text == "#") {
        lex.SkipLine();
        continue;
      }
      if (!Is(t.text, "BEGIN_SCENE"))
        lex.Fail(t, "a Tachyon scene begins with BEGIN_SCENE, not " + Quoted(t.text) +
                        " (only # comments may come before it)");
      break;
    }
    lex.Expect("RESOLUTION", "the scene");
    scene_.width = lex.Int("the resolution's width", 1, 32768);
    scene_.height = lex.Int("the resolution's height", 1, 32768);
  }

  // Statements until END_SCENE or the end of the file (an included file's END_SCENE ends it
  // alone, as in Tachyon).
  void ReadStatements(Lexer& lex, bool top) {
    for (;;) {
      if (top) TakeReadAhead(lex);
      if (lex.AtEnd()) return;
      const Token t = lex.Next("a statement");
      const std::string k = UpperCase(t.text);
      if (k == "#") {
        lex.SkipLine();
      } else if (k == "END_SCENE") {
        return;
      } else if (k == "SPHERE") {
        ReadSphere(lex);
      } else if (k == "FCYLINDER") {
        ReadFiniteCylinder(lex);
      } else if (k == "CYLINDER") {
        ReadCylinder(lex);
      } else if (k == "RING") {
        ReadRing(lex);
      } else if (k == "PLANE") {
        ReadPlane(lex);
      } else if (k == "BOX") {
        ReadBox(lex);
      } else if (k == "TRI") {
        ReadTriangle(lex, TriangleKind::kFlat);
      } else if (k == "STRI") {
        ReadTriangle(lex, TriangleKind::kSmooth);
      } else if (k == "VCSTRI") {
        ReadTriangle(lex, TriangleKind::kColored);
      } else if (k == "VERTEXARRAY") {
        ReadVertexArray(lex, t);
      } else if (k == "POLYCYLINDER") {
        ReadPolyCylinder(lex);
      } else if (k == "SCAPE") {
        ReadScape(lex, t);
      } else if (k == "TPOLYFILE") {
        ReadTpolyFile(lex, t);
      } else if (k == "IMAGEDEF") {
        ReadImageDef(lex, t);
      } else if (k == "TEXDEF") {
        const Token name = lex.Next("the texture's name");
        const MaterialId id = MaterialFor(ReadTextureBody(lex, false));
        texdefs_.emplace(std::string(name.text), id);  // the first definition wins
      } else if (k == "TEXALIAS") {
        const Token alias = lex.Next("the alias");
        const Token name = lex.Next("the texture it names");
        texdefs_.emplace(std::string(alias.text), NamedTexture(lex, name));
      } else if (k == "LIGHT") {
        ReadLight(lex, LightKind::kPoint);
      } else if (k == "SPOTLIGHT") {
        ReadLight(lex, LightKind::kSpot);
      } else if (k == "DIRECTIONAL_LIGHT") {
        ReadDirectionalLight(lex);
      } else if (k == "SKY_LIGHT") {
        ReadSkyLight(lex);
      } else if (k == "SHADER_MODE") {
        ReadShaderMode(lex);
      } else if (k == "CAMERA") {
        ReadCamera(lex);
      } else if (k == "BACKGROUND") {
        scene_.background = lex.Color("the background");
      } else if (k == "BACKGROUND_GRADIENT") {
        ReadBackgroundGradient(lex);
      } else if (k == "FOG") {
        ReadFog(lex);
      } else if (k == "INCLUDE") {
        ReadInclude(lex);
      } else if (k == "START_CLIPGROUP") {
        ReadClipGroup(lex);
      } else if (k == "END_CLIPGROUP") {
        EndClipGroup();
      } else if (k == "SCALARVOL") {
        lex.Fail(t, "SCALARVOL: volume rendering is not supported");
      } else if (k == "MGFFILE") {
        lex.Fail(t, "MGFFILE: MGF files are not read (Tachyon's own build lacks them too)");
      } else if (k == "BEGIN_SCENE" || k == "RESOLUTION") {
        lex.Fail(t, std::string(t.text) + " again: " +
                        (top ? "a scene has one" : "an included file holds statements only"));
      } else {
        lex.Fail(t, "expected an object, light or setting, found " + Quoted(t.text) +
                        Suggest(k, KnownStatements()));
      }
    }
  }

  static const std::vector<std::string>& KnownStatements() {
    static const std::vector<std::string> kKnown = {
        "SPHERE",       "FCYLINDER", "CYLINDER",   "RING",      "PLANE",
        "BOX",          "TRI",       "STRI",       "VCSTRI",    "VERTEXARRAY",
        "POLYCYLINDER", "SCAPE",     "TPOLYFILE",  "IMAGEDEF",  "TEXDEF",
        "TEXALIAS",     "LIGHT",     "SPOTLIGHT",  "SKY_LIGHT", "DIRECTIONAL_LIGHT",
        "SHADER_MODE",  "CAMERA",    "BACKGROUND", "FOG",       "BACKGROUND_GRADIENT",
        "INCLUDE",      "END_SCENE"};
    return kKnown;
  }

  // ---- textures ----

  // A texture reference: TEXTURE and a body, or a name.
  MaterialId TextureRef(Lexer& lex) {
    const Token t = lex.Next("the object's texture");
    if (Is(t.text, "TEXTURE")) return MaterialFor(ReadTextureBody(lex, false));
    return NamedTexture(lex, t);
  }

  MaterialId NamedTexture(Lexer& lex, const Token& name) {
    const auto it = texdefs_.find(std::string(name.text));
    if (it == texdefs_.end())
      lex.Fail(name, "no texture named " + Quoted(name.text) +
                         " is defined before it (TEXDEF), nor is it a TEXTURE block");
    return it->second;
  }

  // `ahead`: read ahead of the reading proper, on another thread, which warns of nothing
  // and opens no file: such a body is left to the reading proper (Bail).
  TextureBody ReadTextureBody(Lexer& lex, bool vertex_colors, bool ahead = false) {
    TextureBody b;
    b.ambient = lex.Keyed("AMBIENT", "the texture");
    b.diffuse = lex.Keyed("DIFFUSE", "the texture");
    b.specular = lex.Keyed("SPECULAR", "the texture");
    b.opacity = lex.Keyed("OPACITY", "the texture");
    Token t = lex.Next("the texture's COLOR");
    if (Is(t.text, "TRANSMODE")) {
      const Token mode = lex.Next("the transparency mode");
      b.raster3d = Is(mode.text, "R3D");
      t = lex.Next("the texture's COLOR");
    }
    if (Is(t.text, "OUTLINE")) {
      b.outline = lex.Number("the outline");
      b.outline_width = lex.Keyed("OUTLINE_WIDTH", "the outline");
      t = lex.Next("the texture's COLOR");
    }
    if (Is(t.text, "PHONG")) {
      const Token type = lex.Next("the highlight's kind");
      b.metal = Is(type.text, "METAL");  // any other word is PLASTIC, as in Tachyon
      b.phong = lex.Number("the highlight");
      b.phong_size = lex.Keyed("PHONG_SIZE", "the highlight");
      t = lex.Next("the texture's COLOR");
    }
    if (vertex_colors) {
      if (!Is(t.text, "VCST"))
        lex.Fail(t, "a vertex-coloured triangle's texture ends with VCST, not " + Quoted(t.text));
      return b;
    }
    if (!Is(t.text, "COLOR"))
      lex.Fail(t, "the texture: expected COLOR (or TRANSMODE, OUTLINE or PHONG before it), found " +
                      Quoted(t.text));
    b.color = lex.Color("the texture's colour");
    const Token fn = lex.Expect("TEXFUNC", "the texture");
    (void)fn;
    const Token number = lex.Next("the texture function");
    int f = 0;
    if (!ParseInt(number.text, &f))
      lex.Fail(number, "TEXFUNC: expected a whole number, found " + Quoted(number.text));
    ProceduralTexture& p = b.procedural;
    if (ahead && (f < 0 || f >= 7)) throw Bail{};
    if (f < 0 || f > 10) {
      Warn(lex.Loc(number), "TEXFUNC " + std::to_string(f) +
                                " is no texture function; the colour is used, as Tachyon does");
      f = 0;
    }
    p.function = static_cast<TextureFunction>(f);
    if (f >= 7) p.image = Image(lex, lex.Next("the texture's image"), f == 10);
    if (f >= 1) {
      p.center = lex.KeyedVector("CENTER", "the texture function");
      p.rotate = lex.KeyedVector("ROTATE", "the texture function");
      p.scale = lex.KeyedVector("SCALE", "the texture function");
    }
    if (f >= 9) {
      p.uaxis = lex.KeyedVector("UAXIS", "the image map");
      p.vaxis = lex.KeyedVector("VAXIS", "the image map");
    }
    if (f == 10) p.waxis = lex.KeyedVector("WAXIS", "the image map");
    return b;
  }

  MaterialId MaterialFor(const TextureBody& b) {
    const auto key = b.Key();
    const auto it = materials_.find(key);
    if (it != materials_.end()) return it->second;
    Material m;
    m.name = "texture " + std::to_string(scene_.materials.size());
    m.pigment.color = b.color;
    m.ambient = b.ambient;
    m.diffuse = b.diffuse;
    m.reflection = RGB(b.specular);
    m.transmission = RGB(std::clamp(1.0f - b.opacity, 0.0f, 1.0f));
    m.specular = b.phong;
    m.shininess = b.phong_size;
    m.phong_metal = b.metal;
    m.raster3d = b.raster3d;
    m.outline = b.outline;
    m.outline_width = b.outline_width;
    m.procedural = b.procedural;
    const MaterialId id = scene_.AddMaterial(std::move(m));
    materials_.emplace(key, id);
    return id;
  }

  // Tachyon's default texture, for VERTEXARRAY triangles before their TEXTURE.
  MaterialId DefaultMaterial() { return MaterialFor(TextureBody{}); }

  // ---- images ----

  // The texture index of an image map: an IMAGEDEF's name, else a file.
  int32_t Image(Lexer& lex, const Token& name, bool volume) {
    const std::string key(name.text);
    if (const auto it = images_.find(key); it != images_.end()) return it->second;
    const std::string resolved = Resolve(key);
    const std::string where = lex.Loc(name).ToString();
    if (!files_.Has(resolved))
      throw InputError(lex.Loc(name), "image " + Quoted(key) + " is not there (" + resolved + ")");
    Texture t = DecodeTexture(files_.Read(resolved, where), key, where, TexelRoom());
    // Tachyon's v = 0 is the top row of a PPM or JPEG file and the bottom row of a Targa or
    // PNG one; rows are kept so that row 0 is v = 0.
    const std::string& bytes = files_.Read(resolved, where);
    const bool top_down =
        bytes.size() >= 2 && ((bytes[0] == 'P' && (bytes[1] == '6' || bytes[1] == '5')) ||
                              (static_cast<unsigned char>(bytes[0]) == 0xff &&
                               static_cast<unsigned char>(bytes[1]) == 0xd8));
    if (!top_down) FlipRows(&t);
    (void)volume;
    return AddImage(key, std::move(t));
  }

  static void FlipRows(Texture* t) {
    const size_t row = 4 * static_cast<size_t>(t->width);
    for (int y = 0; y < t->height / 2; ++y)
      std::swap_ranges(t->rgba.begin() + static_cast<ptrdiff_t>(y * row),
                       t->rgba.begin() + static_cast<ptrdiff_t>((y + 1) * row),
                       t->rgba.begin() + static_cast<ptrdiff_t>((t->height - 1 - y) * row));
  }

  int64_t TexelRoom() const {
    int64_t used = 0;
    for (const Texture& t : scene_.textures) used += int64_t{t.width} * t.height * t.depth;
    return std::max<int64_t>(1, kMaxSceneTextureTexels - used);
  }

  int32_t AddImage(const std::string& key, Texture t) {
    scene_.textures.push_back(std::move(t));
    const auto id = static_cast<int32_t>(scene_.textures.size() - 1);
    images_.emplace(key, id);
    return id;
  }

  void ReadImageDef(Lexer& lex, const Token& at) {
    const Token name = lex.Next("the image's name");
    const Token format = lex.Expect("FORMAT", "the image");
    (void)format;
    const Token kind = lex.Next("the image's format");
    if (!Is(kind.text, "RGB24"))
      lex.Fail(kind, "IMAGEDEF: the format must be RGB24, not " + Quoted(kind.text));
    lex.Expect("RESOLUTION", "the image");
    Texture t;
    t.name = std::string(name.text);
    t.width = lex.Int("the image's width", 1, 8192);
    t.height = lex.Int("the image's height", 1, 8192);
    t.depth = lex.Int("the image's depth", 1, 8192);
    if (int64_t{t.width} * t.height * t.depth > TexelRoom())
      lex.Fail(at, "IMAGEDEF " + Quoted(name.text) + " holds more texels than a scene may (" +
                       std::to_string(kMaxSceneTextureTexels) + " in all)");
    lex.Expect("ENCODING", "the image");
    const Token encoding = lex.Next("the image's encoding");
    if (!Is(encoding.text, "HEX"))
      lex.Fail(encoding, "IMAGEDEF: the encoding must be HEX, not " + Quoted(encoding.text));
    const size_t texels = static_cast<size_t>(t.width) * t.height * t.depth;
    t.rgba.resize(4 * texels);
    for (size_t i = 0; i < texels; ++i) {
      const Token hex = lex.Next("a texel of the image");
      uint8_t rgb[3];
      if (!ParseHexTexel(hex.text, rgb))
        lex.Fail(hex, "IMAGEDEF: a texel is 3, 6, 9 or 12 hex digits, not " + Quoted(hex.text));
      std::copy(rgb, rgb + 3, &t.rgba[4 * i]);
      t.rgba[4 * i + 3] = 255;
    }
    images_.erase(std::string(name.text));
    AddImage(std::string(name.text), std::move(t));
  }

  // A texel written as rgb, rrggbb, rrrgggbbb or rrrrggggbbbb hex digits, to 8 bits.
  static bool ParseHexTexel(std::string_view s, uint8_t* rgb) {
    if (s.size() != 3 && s.size() != 6 && s.size() != 9 && s.size() != 12) return false;
    const size_t n = s.size() / 3;
    for (size_t c = 0; c < 3; ++c) {
      unsigned v = 0;
      for (size_t k = 0; k < n; ++k) {
        const char ch = s[c * n + k];
        const int d = ch >= '0' && ch <= '9'   ? ch - '0'
                      : ch >= 'a' && ch <= 'f' ? ch - 'a' + 10
                      : ch >= 'A' && ch <= 'F' ? ch - 'A' + 10
                                               : -1;
        if (d < 0) return false;
        v = v * 16 + static_cast<unsigned>(d);
      }
      rgb[c] = static_cast<uint8_t>(n == 1 ? v * 17 : n == 2 ? v : n == 3 ? v >> 4 : v >> 8);
    }
    return true;
  }

  // ---- objects ----

  void ReadSphere(Lexer& lex) {
    scene_.spheres.push_back(ParseSphere(lex, [&](Lexer& l) { return TextureRef(l); }));
  }

  // SPHERE's and FCYLINDER's arguments, the material from texture(lex): the reading proper
  // and the read-ahead share them.
  template <typename TextureOf>
  Sphere ParseSphere(Lexer& lex, TextureOf&& texture) {
    Sphere s;
    s.center = lex.KeyedPoint("CENTER", "the sphere");
    s.radius = Radius(lex, "the sphere");
    s.material = texture(lex);
    return s;
  }
  // Empty where the axis has no length: nothing to see (Tachyon's too).
  template <typename TextureOf>
  std::optional<Cone> ParseFiniteCylinder(Lexer& lex, TextureOf&& texture) {
    const Vec3f base = lex.KeyedPoint("BASE", "the cylinder");
    const Vec3f apex = lex.KeyedPoint("APEX", "the cylinder");
    const float r = Radius(lex, "the cylinder");
    const MaterialId material = texture(lex);
    if (!(Length(apex - base) > 0)) return std::nullopt;
    return Cone{base, r, apex, r, material, false};
  }

  float Radius(Lexer& lex, const char* what) {
    lex.Expect("RAD", what);
    const Token at = lex.Next("the radius");
    float r;
    if (!ParseFloat(at.text, &r))
      lex.Fail(at, std::string(what) + ": expected a radius, found " + Quoted(at.text));
    if (!(r > 0) || r > kMaxCoordinate)
      lex.Fail(at, std::string(what) + ": the radius must be above 0 and within range, not " +
                       Quoted(at.text));
    return r;
  }

  void AddCylinder(const Vec3f& base, const Vec3f& apex, float radius, MaterialId material) {
    if (!(Length(apex - base) > 0)) return;  // no axis, nothing to see (Tachyon's too)
    scene_.cones.push_back(Cone{base, radius, apex, radius, material, false});
  }

  void ReadFiniteCylinder(Lexer& lex) {
    if (auto c = ParseFiniteCylinder(lex, [&](Lexer& l) { return TextureRef(l); }))
      scene_.cones.push_back(*c);
  }

  // A direction after `keyword`, of some length, made a unit one.
  Vec3f Direction(Lexer& lex, std::string_view keyword, const char* what) {
    const Token at = lex.Expect(keyword, what);
    const Vec3f d = lex.Vector(what);
    if (!(Length(d) > 0))
      lex.Fail(at, std::string(what) + ": " + std::string(keyword) + " has no length");
    return Normalize(d);
  }

  // An infinite cylinder, as one that ends out of reach.
  void ReadCylinder(Lexer& lex) {
    const Vec3f center = lex.KeyedPoint("CENTER", "the cylinder");
    const Vec3f axis = Direction(lex, "AXIS", "the cylinder");
    const float r = Radius(lex, "the cylinder");
    AddCylinder(center - axis * kFarDisc, center + axis * kFarDisc, r, TextureRef(lex));
  }

  void ReadRing(Lexer& lex) {
    Disc d;
    d.center = lex.KeyedPoint("CENTER", "the ring");
    d.normal = Direction(lex, "NORMAL", "the ring");
    const Token inner_at = lex.Expect("INNER", "the ring");
    d.inner = lex.Number("the ring's inner radius");
    d.outer = lex.Keyed("OUTER", "the ring");
    if (!(d.inner >= 0) || !(d.outer > d.inner) || d.outer > kMaxCoordinate)
      lex.Fail(inner_at, "the ring's radii must satisfy 0 <= INNER < OUTER");
    d.material = TextureRef(lex);
    scene_.discs.push_back(d);
  }

  void ReadPlane(Lexer& lex) {
    Disc d;
    d.center = lex.KeyedPoint("CENTER", "the plane");
    d.normal = Direction(lex, "NORMAL", "the plane");
    d.outer = kFarDisc;
    d.material = TextureRef(lex);
    scene_.discs.push_back(d);
  }

  void ReadBox(Lexer& lex) {
    Box b;
    const Token at = lex.Expect("MIN", "the box");
    b.min = lex.Point("the box's corner");
    b.max = lex.KeyedPoint("MAX", "the box");
    if (!(b.min.x <= b.max.x && b.min.y <= b.max.y && b.min.z <= b.max.z))
      lex.Fail(at, "the box's MIN must not exceed its MAX on any axis");
    b.material = TextureRef(lex);
    scene_.boxes.push_back(b);
  }

  // The mesh a material's triangles of one kind gather in.
  TriangleMesh& MeshFor(MaterialId material, TriangleKind kind) {
    const auto key = std::make_pair(material, static_cast<int>(kind));
    auto it = mesh_of_.find(key);
    if (it == mesh_of_.end()) {
      TriangleMesh m;
      m.name = "triangles " + std::to_string(pending_meshes_.size());
      m.material = material;
      pending_meshes_.push_back(std::move(m));
      it = mesh_of_.emplace(key, pending_meshes_.size() - 1).first;
    }
    return pending_meshes_[it->second];
  }

  // Appends a triangle, unless it has no area (Tachyon drops those too), counted.
  void AddTriangle(MaterialId material, TriangleKind kind, const Vec3f* v, const Vec3f* n,
                   const RGB* c, const FileLoc& at) {
    if (ZeroArea(v[0], v[1], v[2])) {
      if (degenerate_++ == 0) first_degenerate_ = at;
      return;
    }
    TriangleMesh& m = MeshFor(material, kind);
    const auto base = static_cast<uint32_t>(m.positions.size());
    for (int k = 0; k < 3; ++k) {
      m.positions.push_back(v[k]);
      if (kind != TriangleKind::kFlat) m.normals.push_back(n[k]);
      if (kind == TriangleKind::kColored) m.colors.push_back(c[k]);
    }
    m.indices.insert(m.indices.end(), {base, base + 1, base + 2});
  }

  void ReadTriangle(Lexer& lex, TriangleKind kind) {
    Vec3f v[3], n[3];
    RGB c[3];
    const char* what = kind == TriangleKind::kFlat ? "the triangle" : "the smooth triangle";
    const Token at = lex.Expect("V0", what);
    v[0] = lex.Point("the triangle's vertex");
    v[1] = lex.KeyedPoint("V1", what);
    v[2] = lex.KeyedPoint("V2", what);
    if (kind != TriangleKind::kFlat)
      for (int k = 0; k < 3; ++k) {
        const char name[3] = {'N', static_cast<char>('0' + k), 0};
        n[k] = lex.KeyedVector(name, what);
      }
    MaterialId material;
    if (kind == TriangleKind::kColored) {
      for (int k = 0; k < 3; ++k) {
        const char name[3] = {'C', static_cast<char>('0' + k), 0};
        lex.Expect(name, what);
        c[k] = lex.Color("the vertex colour");
      }
      material = MaterialFor(ReadTextureBody(lex, true));
    } else {
      material = TextureRef(lex);
    }
    AddTriangle(material, kind, v, n, c, lex.Loc(at));
  }

  // VERTEXARRAY NUMVERTS n COORDS ... NORMALS ... [COLORS ...] then TEXTURE bodies and
  // TRIMESH and TRISTRIP blocks in any order, until END_VERTEXARRAY: one mesh per texture.
  void ReadVertexArray(Lexer& lex, const Token& at) {
    lex.Expect("NUMVERTS", "the vertex array");
    const int n = lex.Int("the vertex count", 1, kMaxVertices);
    std::vector<Vec3f> coords(static_cast<size_t>(n)), normals(static_cast<size_t>(n));
    lex.Expect("COORDS", "the vertex array");
    for (Vec3f& p : coords) p = lex.Point("a vertex");
    lex.Expect("NORMALS", "the vertex array");
    for (Vec3f& v : normals) v = lex.Vector("a vertex normal");
    std::vector<RGB> colors;
    MaterialId material = DefaultMaterial();
    std::map<MaterialId, size_t> mesh_of;  // this array's meshes, one per texture
    auto mesh = [&]() -> TriangleMesh& {
      auto it = mesh_of.find(material);
      if (it == mesh_of.end()) {
        TriangleMesh m;
        m.name = "vertex array " + std::to_string(vertex_arrays_) + " texture " +
                 std::to_string(mesh_of.size());
        m.material = material;
        m.positions = coords;
        m.normals = normals;
        if (!colors.empty()) m.colors = colors;
        pending_meshes_.push_back(std::move(m));
        it = mesh_of.emplace(material, pending_meshes_.size() - 1).first;
      }
      return pending_meshes_[it->second];
    };
    auto index = [&](const char* what) {
      const Token t = lex.Next(what);
      int i;
      if (!ParseInt(t.text, &i))
        lex.Fail(t, std::string(what) + ": expected a vertex index, found " + Quoted(t.text));
      if (i < 0 || i >= n)
        lex.Fail(t, std::string(what) + " " + std::to_string(i) +
                        " is not a vertex of the array (0 to " + std::to_string(n - 1) + ")");
      return static_cast<uint32_t>(i);
    };
    auto triangle = [&](uint32_t a, uint32_t b, uint32_t c, const Token& where) {
      if (ZeroArea(coords[a], coords[b], coords[c])) {
        if (degenerate_++ == 0) first_degenerate_ = lex.Loc(where);
        return;
      }
      mesh().indices.insert(mesh().indices.end(), {a, b, c});
    };
    for (;;) {
      const Token t = lex.Next("END_VERTEXARRAY");
      const std::string k = UpperCase(t.text);
      if (k == "END_VERTEXARRAY") break;
      if (k == "COLORS") {
        if (!mesh_of.empty())
          lex.Fail(t, "COLORS must come before the array's first TRIMESH or TRISTRIP");
        colors.resize(static_cast<size_t>(n));
        for (RGB& c : colors) c = lex.Color("a vertex colour");
      } else if (k == "TEXTURE") {
        material = MaterialFor(ReadTextureBody(lex, false));
      } else if (k == "TRIMESH") {
        const int m = lex.Int("the triangle count", 0, kMaxVertices);
        for (int i = 0; i < m; ++i) {
          const uint32_t a = index("a triangle's vertex"), b = index("a triangle's vertex"),
                         c = index("a triangle's vertex");
          triangle(a, b, c, t);
        }
      } else if (k == "TRISTRIP") {
        const int m = lex.Int("the strip's length", 0, kMaxVertices);
        std::vector<uint32_t> strip(static_cast<size_t>(m));
        for (uint32_t& i : strip) i = index("a strip's vertex");
        // Every other triangle is turned, so that the strip's triangles all wind alike.
        for (int i = 0; i + 2 < m; ++i)
          if (i % 2 == 0)
            triangle(strip[i], strip[i + 1], strip[i + 2], t);
          else
            triangle(strip[i + 1], strip[i], strip[i + 2], t);
      } else {
        lex.Fail(t,
                 "the vertex array: expected COLORS, TEXTURE, TRIMESH, TRISTRIP or "
                 "END_VERTEXARRAY, found " +
                     Quoted(t.text));
      }
    }
    (void)at;
    ++vertex_arrays_;
  }

  void ReadPolyCylinder(Lexer& lex) {
    lex.Expect("POINTS", "the polycylinder");
    const int n = lex.Int("the polycylinder's points", 1, 1 << 24);
    std::vector<Vec3f> p(static_cast<size_t>(n));
    for (Vec3f& q : p) q = lex.Point("a polycylinder point");
    const float r = Radius(lex, "the polycylinder");
    const MaterialId material = TextureRef(lex);
    scene_.spheres.push_back(Sphere{p[0], r, material, false});
    for (size_t i = 1; i < p.size(); ++i) {
      AddCylinder(p[i - 1], p[i], r, material);
      scene_.spheres.push_back(Sphere{p[i], r, material, false});
    }
  }

  void ReadScape(Lexer& lex, const Token& at);
  void ReadTpolyFile(Lexer& lex, const Token& at);

  // ---- lights, camera and settings ----

  void ReadLight(Lexer& lex, LightKind kind) {
    Light l;
    l.kind = kind;
    const char* what = kind == LightKind::kSpot ? "the spotlight" : "the light";
    l.position = lex.KeyedPoint("CENTER", what);
    lex.Expect("RAD", what);
    const float rad = lex.Number("the light's radius");
    if (!(rad >= 0)) throw InputError(lex.EndLoc(), std::string(what) + ": RAD must be 0 or more");
    if (kind == LightKind::kSpot) {
      const Token d = lex.Expect("DIRECTION", what);
      const Vec3f dir = lex.Vector("the spotlight's direction");
      if (!(Length(dir) > 0)) lex.Fail(d, "the spotlight's direction has no length");
      l.direction = Normalize(dir);
      l.spot_inner = static_cast<float>(lex.Keyed("FALLOFF_START", what) * kTachyonPi / 180);
      l.spot_outer = static_cast<float>(lex.Keyed("FALLOFF_END", what) * kTachyonPi / 180);
    }
    Token t = lex.Next("the light's COLOR");
    if (Is(t.text, "ATTENUATION")) {
      l.attenuation[0] = lex.Keyed("CONSTANT", "the attenuation");
      l.attenuation[1] = lex.Keyed("LINEAR", "the attenuation");
      l.attenuation[2] = lex.Keyed("QUADRATIC", "the attenuation");
      t = lex.Next("the light's COLOR");
    }
    if (!Is(t.text, "COLOR"))
      lex.Fail(t, std::string(what) + ": expected COLOR, found " + Quoted(t.text));
    l.color = lex.Color("the light's colour");
    scene_.lights.push_back(l);
    // A light of some size is seen as a ball of its colour, unshaded, casting no shadow.
    if (rad > 0) {
      Material m;
      m.name = "light " + std::to_string(scene_.lights.size() - 1);
      m.pigment.color = l.color;
      m.emissive = true;
      m.transmission = RGB(1);  // shadow rays pass it
      m.ambient = m.diffuse = 0;
      scene_.spheres.push_back(Sphere{l.position, rad, scene_.AddMaterial(std::move(m)), false});
    }
  }

  void ReadDirectionalLight(Lexer& lex) {
    Light l;
    l.kind = LightKind::kDirectional;
    const Token d = lex.Expect("DIRECTION", "the directional light");
    const Vec3f dir = lex.Vector("the light's direction");
    if (!(Length(dir) > 0)) lex.Fail(d, "the directional light's direction has no length");
    l.direction = Normalize(dir);
    lex.Expect("COLOR", "the directional light");
    l.color = lex.Color("the light's colour");
    scene_.lights.push_back(l);
  }

  // Ambient occlusion from a sky of this colour, the direct lights kept as they are.
  void ReadSkyLight(Lexer& lex) {
    lex.Expect("NUMSAMPLES", "the sky light");
    scene_.look.ao_samples = lex.Int("the sky light's samples", 0, 65536);
    lex.Expect("COLOR", "the sky light");
    scene_.look.ao_color = lex.Color("the sky light's colour");
  }

  void ReadShaderMode(Lexer& lex) {
    const Token mode = lex.Next("the shader mode");
    const std::string m = UpperCase(mode.text);
    TachyonLook& look = scene_.look;
    if (m == "FULL")
      look.shader = TachyonShader::kFull;
    else if (m == "MEDIUM")
      look.shader = TachyonShader::kMedium;
    else if (m == "LOW")
      look.shader = TachyonShader::kLow;
    else if (m == "LOWEST")
      look.shader = TachyonShader::kLowest;
    else
      lex.Fail(mode,
               "SHADER_MODE: expected FULL, MEDIUM, LOW or LOWEST, found " + Quoted(mode.text));
    for (;;) {
      const Token t = lex.Next("END_SHADER_MODE");
      const std::string k = UpperCase(t.text);
      if (k == "END_SHADER_MODE") return;
      if (k == "SHADOW_FILTER_ON")
        look.shadow_filter = true;
      else if (k == "SHADOW_FILTER_OFF")
        look.shadow_filter = false;
      else if (k == "TRANS_MAX_SURFACES")
        look.trans_max_surfaces = lex.Int("TRANS_MAX_SURFACES", 0, 2147483646);
      else if (k == "TRANS_ORIG")
        look.trans_vmd = look.trans_raster3d = false;
      else if (k == "TRANS_RASTER3D")
        look.trans_raster3d = true;
      else if (k == "TRANS_VMD")
        look.trans_vmd = true;
      else if (k == "FOG_VMD")
        look.fog_vmd = true;
      else if (k == "FOG_RADIAL" || k == "FOG_NORMAL")
        look.fog_vmd = false;
      else if (k == "AMBIENT_OCCLUSION") {
        lex.Expect("AMBIENT_COLOR", "the ambient occlusion");
        look.ao_color = lex.Color("the ambient occlusion's colour");
        look.light_scale = lex.Keyed("RESCALE_DIRECT", "the ambient occlusion");
        lex.Expect("SAMPLES", "the ambient occlusion");
        look.ao_samples = lex.Int("the ambient occlusion's samples", 0, 65536);
      } else {
        lex.Fail(t, "SHADER_MODE: unknown option " + Quoted(t.text) +
                        " (known: SHADOW_FILTER_ON, SHADOW_FILTER_OFF, TRANS_MAX_SURFACES, "
                        "TRANS_ORIG, TRANS_RASTER3D, TRANS_VMD, FOG_VMD, AMBIENT_OCCLUSION, "
                        "END_SHADER_MODE)");
      }
    }
  }

  void ReadCamera(Lexer& lex) {
    Camera& c = scene_.camera;
    // A second CAMERA keeps the projection and the lens, and starts the rest afresh.
    c.zoom = 1;
    c.frustum = false;
    Token t = lex.Next("the camera's ZOOM");
    if (Is(t.text, "PROJECTION")) {
      const Token mode = lex.Next("the projection");
      const std::string m = UpperCase(mode.text);
      if (m == "PERSPECTIVE") {
        c.projection = Projection::kPerspective;
      } else if (m == "ORTHOGRAPHIC") {
        c.projection = Projection::kOrthographic;
      } else if (m == "FISHEYE") {
        c.projection = Projection::kFisheye;
      } else if (m == "PERSPECTIVE_DOF") {
        c.projection = Projection::kPerspective;
        // Tachyon's FOCALLENGTH, or VMD's FOCALDIST: where the lens focuses.
        const Token f = lex.Next("the focal distance");
        if (!Is(f.text, "FOCALLENGTH") && !Is(f.text, "FOCALDIST"))
          lex.Fail(f,
                   "PERSPECTIVE_DOF: expected FOCALLENGTH or FOCALDIST, found " + Quoted(f.text));
        c.focal_distance = lex.Number("the focal distance");
        if (!(c.focal_distance > 0)) lex.Fail(f, "the focal distance must be above 0");
        c.aperture = lex.Keyed("APERTURE", "the camera");
        if (!(c.aperture >= 0)) lex.Fail(f, "the aperture must be 0 or more");
      } else {
        lex.Fail(mode,
                 "PROJECTION: expected PERSPECTIVE, ORTHOGRAPHIC, FISHEYE or "
                 "PERSPECTIVE_DOF, found " +
                     Quoted(mode.text));
      }
      t = lex.Next("the camera's ZOOM");
    }
    if (!Is(t.text, "ZOOM")) lex.Fail(t, "the camera: expected ZOOM, found " + Quoted(t.text));
    c.zoom = lex.Number("the zoom");
    if (!(c.zoom > 0)) lex.Fail(t, "the zoom must be above 0");
    const Token a = lex.Expect("ASPECTRATIO", "the camera");
    c.aspect = lex.Number("the aspect ratio");
    if (!(c.aspect > 0)) lex.Fail(a, "the aspect ratio must be above 0");
    lex.Expect("ANTIALIASING", "the camera");
    const int aa = lex.Int("the antialiasing samples", 0, 1023);
    scene_.samples = aa + 1;
    lex.Expect("RAYDEPTH", "the camera");
    scene_.max_depth = lex.Int("the ray depth", 1, 64);
    c.eye = lex.KeyedPoint("CENTER", "the camera");
    const Token v = lex.Expect("VIEWDIR", "the camera");
    const Vec3f view = lex.Vector("the view direction");
    const Vec3f up = lex.KeyedVector("UPDIR", "the camera");
    if (!(Length(view) > 0)) lex.Fail(v, "the view direction has no length");
    if (!(Length(Cross(view, up)) > 0)) lex.Fail(v, "the up direction is parallel to the view");
    c.look_at = c.eye + Normalize(view);
    c.up = up;
    t = lex.Next("END_CAMERA");
    if (Is(t.text, "FRUSTUM")) {
      for (float& w : c.window) w = lex.Number("the frustum");
      if (!(c.window[1] != c.window[0] && c.window[3] != c.window[2]))
        lex.Fail(t, "the frustum has no width or no height");
      c.frustum = true;
      t = lex.Next("END_CAMERA");
    }
    if (!Is(t.text, "END_CAMERA"))
      lex.Fail(t, "the camera: expected END_CAMERA, found " + Quoted(t.text));
  }

  void ReadBackgroundGradient(Lexer& lex) {
    const Token kind = lex.Next("the gradient's kind");
    TachyonLook& look = scene_.look;
    if (Is(kind.text, "SKY_SPHERE"))
      look.sky = SkyKind::kSphere;
    else if (Is(kind.text, "SKY_ORTHO_PLANE"))
      look.sky = SkyKind::kOrthoPlane;
    else
      lex.Fail(kind, "BACKGROUND_GRADIENT: expected SKY_SPHERE or SKY_ORTHO_PLANE, found " +
                         Quoted(kind.text));
    look.sky_up = lex.KeyedVector("UPDIR", "the gradient");
    look.sky_top = lex.Keyed("TOPVAL", "the gradient");
    look.sky_bottom = lex.Keyed("BOTTOMVAL", "the gradient");
    lex.Expect("TOPCOLOR", "the gradient");
    look.sky_top_color = lex.Color("the gradient's top colour");
    lex.Expect("BOTTOMCOLOR", "the gradient");
    look.sky_bottom_color = lex.Color("the gradient's bottom colour");
  }

  void ReadFog(Lexer& lex) {
    const Token kind = lex.Next("the fog's kind");
    TachyonLook& look = scene_.look;
    const std::string k = UpperCase(kind.text);
    if (k == "LINEAR")
      look.fog = FogKind::kLinear;
    else if (k == "EXP")
      look.fog = FogKind::kExp;
    else if (k == "EXP2")
      look.fog = FogKind::kExp2;
    else if (k == "OFF")
      look.fog = FogKind::kNone;
    else
      lex.Fail(kind, "FOG: expected LINEAR, EXP, EXP2 or OFF, found " + Quoted(kind.text));
    look.fog_start = lex.Keyed("START", "the fog");
    look.fog_end = lex.Keyed("END", "the fog");
    look.fog_density = lex.Keyed("DENSITY", "the fog");
    lex.Expect("COLOR", "the fog");
    look.fog_color = lex.Color("the fog's colour");
    if (look.fog == FogKind::kLinear && look.fog_end == look.fog_start)
      lex.Fail(kind, "linear fog needs its START and END apart");
  }

  // ---- files ----

  // A file a scene names: beside the scene file, else as given (Tachyon's own, relative to
  // where it runs).
  std::string Resolve(const std::string& name) const {
    const std::filesystem::path p(name);
    if (p.is_absolute()) return name;
    const std::string beside =
        (std::filesystem::path(path_).parent_path() / p).lexically_normal().string();
    if (files_.Has(beside) || !files_.Has(name)) return beside;
    return name;
  }

  static std::string Canonical(const std::string& path) {
    std::error_code ec;
    const auto c = std::filesystem::weakly_canonical(path, ec);
    return ec ? path : c.string();
  }

  void ReadInclude(Lexer& lex) {
    const Token name = lex.Next("the included file");
    const std::string resolved = Resolve(std::string(name.text));
    const std::string canonical = Canonical(resolved);
    if (std::find(include_stack_.begin(), include_stack_.end(), canonical) != include_stack_.end())
      lex.Fail(name, "INCLUDE " + Quoted(name.text) + " includes a file that is including it");
    if (include_stack_.size() >= 64) lex.Fail(name, "INCLUDE: files nested over 64 deep");
    const std::string& text = files_.Read(resolved, lex.Loc(name).ToString());
    Lexer inner(resolved, text);
    include_stack_.push_back(canonical);
    ReadStatements(inner, /*top=*/false);
    include_stack_.pop_back();
  }

  void Warn(const FileLoc& at, const std::string& message) {
    if (files_.strict()) throw InputError(at, message + " (an error with --strict)");
    std::fprintf(stderr, "warning: %s: %s\n", at.ToString().c_str(), message.c_str());
  }

  // START_CLIPGROUP NUMPLANES n, then n planes "a b c d" keeping a x + b y + c z <= d: the
  // objects that follow, until END_CLIPGROUP or the next group, are clipped by them.
  void ReadClipGroup(Lexer& lex) {
    EndClipGroup();
    lex.Expect("NUMPLANES", "the clip group");
    const int n = lex.Int("the clip group's plane count", 0, kMaxClipPlanes);
    clip_.first_plane = static_cast<uint32_t>(scene_.clip_planes.size());
    clip_.plane_count = static_cast<uint32_t>(n);
    for (int i = 0; i < n; ++i) {
      ClipPlane p;
      p.normal = lex.Vector("a clip plane");
      p.offset = lex.Number("a clip plane's offset");
      scene_.clip_planes.push_back(p);
    }
    clip_.start = Counts();
    clip_.open = n > 0;
    mesh_of_.clear();  // the group's triangles gather in meshes of their own
  }

  void EndClipGroup() {
    if (!clip_.open) return;
    clip_.open = false;
    mesh_of_.clear();
    const std::array<uint32_t, 5> end = Counts();
    for (size_t kind = 0; kind < end.size(); ++kind)
      if (end[kind] > clip_.start[kind])
        pending_clips_.push_back(
            {kind, clip_.start[kind], end[kind], clip_.first_plane, clip_.plane_count});
  }

  // How many objects of each kind there are so far, in the order of their object numbers.
  std::array<uint32_t, 5> Counts() const {
    return {static_cast<uint32_t>(scene_.spheres.size()),
            static_cast<uint32_t>(scene_.cones.size()),
            static_cast<uint32_t>(pending_meshes_.size()),
            static_cast<uint32_t>(scene_.discs.size()), static_cast<uint32_t>(scene_.boxes.size())};
  }

  void Finish() {
    EndClipGroup();
    for (TriangleMesh& m : pending_meshes_) scene_.meshes.push_back(std::move(m));
    const uint32_t first_of_kind[5] = {0, scene_.FirstConeObject(), scene_.FirstMeshObject(),
                                       scene_.FirstDiscObject(), scene_.FirstBoxObject()};
    for (const PendingClip& c : pending_clips_)
      scene_.clip_ranges.push_back({first_of_kind[c.kind] + c.first, first_of_kind[c.kind] + c.end,
                                    c.first_plane, c.plane_count});
    std::sort(
        scene_.clip_ranges.begin(), scene_.clip_ranges.end(),
        [](const ClipRange& a, const ClipRange& b) { return a.first_object < b.first_object; });
    if (degenerate_ > 0)
      std::fprintf(stderr, "warning: %s: skipped %zu triangle%s of zero area (this is the first)\n",
                   first_degenerate_.ToString().c_str(), degenerate_, degenerate_ == 1 ? "" : "s");
  }

  // ---- a big file's spheres and cylinders, read ahead on all cores ----

  // One stretch of the file read ahead: its statements [begin, end), all spheres and finite
  // cylinders, their materials indices into `textures` (each a TEXDEF name, or else an inline
  // body), in the order of their first use.
  struct Chunk {
    size_t begin = 0, end = 0;
    std::vector<Sphere> spheres;
    std::vector<Cone> cones;
    struct Texture {
      std::string_view name;
      TextureBody body;
    };
    std::vector<Texture> textures;
    bool done = false;  // under read_mutex_
  };
  struct Bail {};  // a statement read ahead that the reading proper must read

  static constexpr size_t kReadAheadChunk = size_t{4} << 20;

  static bool StartsObject(std::string_view text, size_t at) {
    for (std::string_view keyword : {std::string_view("SPHERE"), std::string_view("FCYLINDER")}) {
      const size_t end = at + keyword.size();
      if (end < text.size() && IsSpace(text[end]) && Is(text.substr(at, keyword.size()), keyword))
        return true;
    }
    return false;
  }

  // Chunks begin at a line whose first word is SPHERE or FCYLINDER, one every chunk_bytes_
  // or so after `from`. Whether such a line begins a statement (and not a texture named
  // Sphere, say) is for the reading proper to find when it gets there.
  void StartReadAhead(std::string_view text, size_t from) {
    if (text.size() - from < 2 * chunk_bytes_) return;
    cpu_set_t set;
    CPU_ZERO(&set);
    const int cpus = sched_getaffinity(0, sizeof set, &set) == 0 ? CPU_COUNT(&set) : 1;
    if (cpus < 2 && chunk_bytes_ == kReadAheadChunk) return;
    constexpr size_t kLookFor = 1 << 16;  // bytes past a cut to look for such a line
    for (size_t cut = from + chunk_bytes_; cut < text.size();
         cut = std::max(cut, chunks_.empty() ? 0 : chunks_.back().begin) + chunk_bytes_) {
      for (size_t line = text.find('\n', cut);
           line != std::string_view::npos && line < cut + kLookFor;
           line = text.find('\n', line + 1)) {
        size_t at = line + 1;
        while (at < text.size() && (text[at] == ' ' || text[at] == '\t' || text[at] == '\r')) ++at;
        if (StartsObject(text, at)) {
          chunks_.emplace_back().begin = at;
          break;
        }
      }
    }
    if (chunks_.empty()) return;
    read_text_ = text;
    const size_t threads = std::min(chunks_.size(), static_cast<size_t>(std::max(1, cpus)));
    read_ahead_limit_ = 4 * threads;
    for (size_t t = 0; t < threads; ++t) readers_.emplace_back([this] { ReadChunks(); });
  }

  // A reader thread: the next chunk not taken, while the reading proper is not too far
  // behind (so that chunks waiting to be taken hold little memory).
  void ReadChunks() {
    for (;;) {
      const size_t i = next_read_++;
      if (i >= chunks_.size()) return;
      {
        std::unique_lock<std::mutex> lock(read_mutex_);
        read_cv_.wait(lock, [&] { return stop_reading_ || i < taken_ + read_ahead_limit_; });
        if (stop_reading_) return;
      }
      Chunk& c = chunks_[i];
      const size_t stop = i + 1 < chunks_.size() ? chunks_[i + 1].begin : read_text_.size();
      ReadChunk(c, stop);
      std::lock_guard<std::mutex> lock(read_mutex_);
      c.done = true;
      read_cv_.notify_all();
    }
  }

  // Spheres and finite cylinders from c.begin to the first statement at or past `stop`, or
  // to the first other statement, or to the first that fails to read: there the reading
  // proper goes on, and says what is wrong.
  void ReadChunk(Chunk& c, size_t stop) {
    Lexer lex(path_, read_text_, c.begin);
    std::map<std::string_view, uint32_t> named;
    std::map<decltype(TextureBody{}.Key()), uint32_t> bodies;
    auto texture = [&](Lexer& lex) -> uint32_t {
      const Token t = lex.Next("the object's texture");
      if (!Is(t.text, "TEXTURE")) {
        const auto [it, added] = named.emplace(t.text, static_cast<uint32_t>(c.textures.size()));
        if (added) c.textures.push_back({t.text, TextureBody{}});
        return it->second;
      }
      TextureBody body = ReadTextureBody(lex, false, /*ahead=*/true);
      const auto [it, added] = bodies.emplace(body.Key(), static_cast<uint32_t>(c.textures.size()));
      if (added) c.textures.push_back({std::string_view(), std::move(body)});
      return it->second;
    };
    for (;;) {
      c.end = lex.Position();
      if (c.end >= stop || c.end >= read_text_.size()) return;
      try {
        const Token t = lex.Next("a statement");
        if (t.text == "#") {
          lex.SkipLine();
        } else if (Is(t.text, "SPHERE")) {
          c.spheres.push_back(ParseSphere(lex, texture));
        } else if (Is(t.text, "FCYLINDER")) {
          if (auto cone = ParseFiniteCylinder(lex, texture)) c.cones.push_back(*cone);
        } else {
          return;
        }
      } catch (...) {  // an error, a Bail, or no memory: the reading proper meets it too
        return;
      }
    }
  }

  // Where the reading proper has come to a chunk's beginning, at a statement, it takes the
  // chunk's objects and goes on where the chunk ends; a chunk it has passed is dropped.
  void TakeReadAhead(Lexer& lex) {
    while (taken_ < chunks_.size()) {
      Chunk& c = chunks_[taken_];
      const size_t at = lex.Position();
      if (at < c.begin) return;
      {
        std::unique_lock<std::mutex> lock(read_mutex_);
        read_cv_.wait(lock, [&] { return c.done; });
      }
      if (at == c.begin && Take(c)) lex.JumpTo(c.end);
      c = Chunk{};  // its memory back
      std::lock_guard<std::mutex> lock(read_mutex_);
      ++taken_;
      read_cv_.notify_all();
    }
  }

  // The chunk's objects, with its textures made the materials the reading proper would
  // have made, in the same order; false (nothing taken) where a name is not defined yet.
  bool Take(const Chunk& c) {
    std::vector<MaterialId> ids(c.textures.size());
    for (size_t i = 0; i < c.textures.size(); ++i) {
      if (c.textures[i].name.empty()) continue;
      const auto it = texdefs_.find(std::string(c.textures[i].name));
      if (it == texdefs_.end()) return false;
      ids[i] = it->second;
    }
    for (size_t i = 0; i < c.textures.size(); ++i)
      if (c.textures[i].name.empty()) ids[i] = MaterialFor(c.textures[i].body);
    if (!reserved_ && c.end - c.begin >= chunk_bytes_ / 2) {
      // Room for as many more objects as this chunk's share of the rest of the file holds,
      // and never more than the rest could hold (a statement takes 24 bytes at least).
      reserved_ = true;
      const size_t rest = read_text_.size() - c.begin;
      const double scale = 1.05 * static_cast<double>(rest) / static_cast<double>(c.end - c.begin);
      auto more = [&](size_t n) { return std::min(static_cast<size_t>(n * scale), rest / 24); };
      ReserveHuge(scene_.spheres, scene_.spheres.size() + more(c.spheres.size()));
      ReserveHuge(scene_.cones, scene_.cones.size() + more(c.cones.size()));
    }
    const size_t spheres = scene_.spheres.size(), cones = scene_.cones.size();
    scene_.spheres.insert(scene_.spheres.end(), c.spheres.begin(), c.spheres.end());
    scene_.cones.insert(scene_.cones.end(), c.cones.begin(), c.cones.end());
    for (size_t i = spheres; i < scene_.spheres.size(); ++i)
      scene_.spheres[i].material = ids[scene_.spheres[i].material];
    for (size_t i = cones; i < scene_.cones.size(); ++i)
      scene_.cones[i].material = ids[scene_.cones[i].material];
    return true;
  }

  template <typename T>
  static void ReserveHuge(std::vector<T>& v, size_t n) {
    if (n <= v.capacity()) return;
    v.reserve(n);
    AdviseHugePages(v.data(), n * sizeof(T));
  }

  void StopReadAhead() {
    {
      std::lock_guard<std::mutex> lock(read_mutex_);
      stop_reading_ = true;
      read_cv_.notify_all();
    }
    for (std::thread& t : readers_) t.join();
    readers_.clear();
  }

  const std::string& path_;
  SceneFiles& files_;
  const size_t chunk_bytes_;
  std::vector<Chunk> chunks_;
  std::string_view read_text_;
  std::vector<std::thread> readers_;
  std::atomic<size_t> next_read_{0};
  std::mutex read_mutex_;
  std::condition_variable read_cv_;
  size_t read_ahead_limit_ = 0;  // chunks read ahead of the reading proper, at most
  size_t taken_ = 0;  // chunks the reading proper has taken or dropped; under read_mutex_
  bool stop_reading_ = false;
  bool reserved_ = false;  // room made for the objects the chunks hold
  Scene scene_;
  std::map<std::string, MaterialId> texdefs_;
  std::map<decltype(TextureBody{}.Key()), MaterialId> materials_;
  std::map<std::string, int32_t> images_;
  std::map<std::pair<MaterialId, int>, size_t> mesh_of_;
  std::vector<TriangleMesh> pending_meshes_;
  // The open clip group, and the objects of closed ones by kind (Counts's order) and index.
  struct {
    bool open = false;
    uint32_t first_plane = 0, plane_count = 0;
    std::array<uint32_t, 5> start{};
  } clip_;
  struct PendingClip {
    size_t kind;
    uint32_t first, end, first_plane, plane_count;
  };
  std::vector<PendingClip> pending_clips_;
  std::vector<std::string> include_stack_;
  size_t degenerate_ = 0;
  FileLoc first_degenerate_;
  int vertex_arrays_ = 0, scapes_ = 0;
};

// SCAPE RES m n SCALE wx wy CENTER c: Tachyon's fractal landscape, an m x n height field
// grown by midpoint displacement from its corners with Tachyon's own generator seeded by
// m n, so the same hills as Tachyon's; two smooth triangles a cell.
void TachyonReader::ReadScape(Lexer& lex, const Token& at) {
  lex.Expect("RES", "the landscape");
  const int m = lex.Int("the landscape's width in points", 2, 8192);
  const int n = lex.Int("the landscape's depth in points", 2, 8192);
  if (int64_t{m} * n > kMaxVertices) lex.Fail(at, "SCAPE: more points than a mesh may hold");
  lex.Expect("SCALE", "the landscape");
  const double wx = lex.Number("the landscape's width"), wy = lex.Number("the landscape's depth");
  if (!(wx > 0) || !(wy > 0)) lex.Fail(at, "SCAPE: the scale must be above 0");
  const Vec3f c = lex.KeyedPoint("CENTER", "the landscape");
  const MaterialId material = TextureRef(lex);

  uint32_t state = static_cast<uint32_t>(m) * static_cast<uint32_t>(n);
  auto random = [&] {
    state *= 1099087573u;
    return state / 4294967296.0;
  };
  std::vector<double> f(static_cast<size_t>(m) * n, 0.0);
  auto at_xy = [&](int x, int y) -> double& {
    return f[static_cast<size_t>(x) + static_cast<size_t>(m) * y];
  };
  at_xy(0, 0) = random();
  at_xy(m - 1, 0) = random();
  at_xy(0, n - 1) = random();
  at_xy(m - 1, n - 1) = random();
  const double len = std::sqrt(wx * wx + wy * wy);
  auto adjust = [&](int xa, int ya, int x, int y, int xb, int yb) {
    if (at_xy(x, y) != 0) return;
    const double d = std::abs(xa - xb) / static_cast<double>(m) * wx +
                     std::abs(ya - yb) / static_cast<double>(n) * wy;
    const double v = (at_xy(xa, ya) + at_xy(xb, yb)) / 2 + ((random() - 0.5) * d / 4) * (len / 16);
    at_xy(x, y) = std::clamp(v, 0.0, static_cast<double>(m + n));
  };
  // Tachyon's recursion order, for its sequence of random numbers: depth first.
  struct Cell {
    int x1, y1, x2, y2;
  };
  std::vector<Cell> stack{{0, 0, m - 1, n - 1}};
  while (!stack.empty()) {
    const Cell q = stack.back();
    stack.pop_back();
    if (q.x2 - q.x1 < 2 && q.y2 - q.y1 < 2) continue;
    const int x = (q.x1 + q.x2) / 2, y = (q.y1 + q.y2) / 2;
    adjust(q.x1, q.y1, x, q.y1, q.x2, q.y1);
    adjust(q.x2, q.y1, q.x2, y, q.x2, q.y2);
    adjust(q.x1, q.y2, x, q.y2, q.x2, q.y2);
    adjust(q.x1, q.y1, q.x1, y, q.x1, q.y2);
    if (at_xy(x, y) == 0)
      at_xy(x, y) =
          (at_xy(q.x1, q.y1) + at_xy(q.x2, q.y1) + at_xy(q.x2, q.y2) + at_xy(q.x1, q.y2)) / 4;
    // Pushed last first, so that they are taken in Tachyon's order.
    stack.push_back({q.x1, y, x, q.y2});
    stack.push_back({x, y, q.x2, q.y2});
    stack.push_back({x, q.y1, q.x2, y});
    stack.push_back({q.x1, q.y1, x, y});
  }
  TriangleMesh mesh;
  mesh.name = "landscape " + std::to_string(scapes_++);
  mesh.material = material;
  const double dx = wx / (m - 1), dz = wy / (n - 1);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < m; ++x) {
      mesh.positions.emplace_back(static_cast<float>(x * dx + c.x - wx / 2),
                                  static_cast<float>(at_xy(x, y) + c.y),
                                  static_cast<float>(y * dz + c.z - wy / 2));
      Vec3f normal(0, 1, 0);
      if (x == 0 && y == 0) {
        normal = Vec3f(0, 0, 0);  // Tachyon never sets this one: it adds nothing
      } else if (x > 0 && y > 0 && x < m - 1 && y < n - 1) {
        normal =
            Normalize(Vec3f(static_cast<float>(-(at_xy(x + 1, y) - at_xy(x - 1, y)) / (2 * dx)), 1,
                            static_cast<float>(-(at_xy(x, y + 1) - at_xy(x, y - 1)) / (2 * dz))));
      }
      mesh.normals.push_back(normal);
    }
  for (int y = 0; y + 1 < n; ++y)
    for (int x = 0; x + 1 < m; ++x) {
      const auto a = static_cast<uint32_t>(x + m * y);
      const auto mm = static_cast<uint32_t>(m);
      const uint32_t tri[2][3] = {{a, a + 1 + mm, a + 1}, {a, a + mm, a + 1 + mm}};
      for (const auto& t : tri)
        if (!ZeroArea(mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]]))
          mesh.indices.insert(mesh.indices.end(), {t[0], t[1], t[2]});
    }
  pending_meshes_.push_back(std::move(mesh));
}

// TPOLYFILE SCALE s ROT r CENTER c FILE name: the triangles of a file of records "3 x y z x
// y z x y z", each scaled, turned by Tachyon's rotation of r degrees and moved to c.
void TachyonReader::ReadTpolyFile(Lexer& lex, const Token& at) {
  const Vec3f scale = lex.KeyedVector("SCALE", "the triangle file");
  const Vec3f rot = lex.KeyedVector("ROT", "the triangle file");
  const Vec3f center = lex.KeyedPoint("CENTER", "the triangle file");
  lex.Expect("FILE", "the triangle file");
  const Token name = lex.Next("the triangle file's name");
  const MaterialId material = TextureRef(lex);
  const std::string resolved = Resolve(std::string(name.text));
  const std::string& text = files_.Read(resolved, lex.Loc(name).ToString());
  const double ax = rot.x * kTachyonPi / 180, ay = rot.y * kTachyonPi / 180,
               az = rot.z * kTachyonPi / 180;
  const double cx = std::cos(ax), sx = std::sin(ax), cy = std::cos(ay), sy = std::sin(ay),
               cz = std::cos(az), sz = std::sin(az);
  // Tachyon's matrix, its last row as it is (not a standard Euler rotation's).
  const double r[3][3] = {{cy * cz, sx * sy * cz - cx * sz, sx * sz + cx * cz * sy},
                          {cy * sz, cx * cz + sx * sy * sz, cx * sy * sz - sx * cz},
                          {sy, sx * cy, cx * cy}};
  Lexer file(resolved, text);
  while (!file.AtEnd()) {
    const Token count = file.Next("a triangle's vertex count");
    if (count.text != "3") break;  // Tachyon stops there too
    Vec3f v[3];
    for (Vec3f& p : v) {
      const Vec3f w = file.Vector("a vertex");
      const Vec3f q(w.x * scale.x, w.y * scale.y, w.z * scale.z);
      const Vec3f turned(static_cast<float>(r[0][0] * q.x + r[0][1] * q.y + r[0][2] * q.z),
                         static_cast<float>(r[1][0] * q.x + r[1][1] * q.y + r[1][2] * q.z),
                         static_cast<float>(r[2][0] * q.x + r[2][1] * q.y + r[2][2] * q.z));
      p = turned + center;
      if (!WithinCoordinateRange(p)) file.Fail(count, "a vertex lies" + std::string(kBeyondRange));
    }
    const Vec3f ordered[3] = {v[1], v[0], v[2]};
    AddTriangle(material, TriangleKind::kFlat, ordered, nullptr, nullptr, file.Loc(count));
  }
  (void)at;
}

}  // namespace

Scene LoadTachyonScene(const std::string& path, SceneFiles& files, size_t chunk_bytes) {
  return TachyonReader(path, files, chunk_bytes).Load();
}

}  // namespace rowtrace
