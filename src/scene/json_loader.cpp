// JSON scenes. nlohmann-json does the lexing and syntax checks through its SAX interface;
// the handler here builds a compact tree that remembers where each value starts, so that
// every error, semantic ones included, can name its line and column.
#include "scene/json_loader.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <string_view>

#include "core/error.h"
#include "core/text.h"
#include "core/transform.h"
#include "scene/json_tree.h"
#include "scene/load_scene.h"
#include "scene/mesh_import.h"
#include "scene/polygon_triangulation.h"

namespace rowtrace {

namespace {

struct Range {
  double lo = -INFINITY, hi = INFINITY;
  bool lo_open = false, hi_open = false;

  bool Contains(double v) const {
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  std::string Describe() const {
    if (std::isinf(hi)) return (lo_open ? "greater than " : "at least ") + FormatNumber(lo);
    if (lo_open && hi_open)
      return "between " + FormatNumber(lo) + " and " + FormatNumber(hi) + " (exclusive)";
    if (lo_open) return "greater than " + FormatNumber(lo) + " and at most " + FormatNumber(hi);
    return "from " + FormatNumber(lo) + " to " + FormatNumber(hi);
  }
};
constexpr Range kAny{};
constexpr Range kNonNegative{0, INFINITY, false, false};
constexpr Range kPositive{0, INFINITY, true, false};
constexpr Range kUnit{0, 1, false, false};
// Colours and weights that light is multiplied by: past this their sums could overflow.
constexpr Range kBrightness{0, Scene::kBrightestSurface, false, false};
constexpr int kMaxFrames = 1000000;

const std::vector<JsonObjectKeys> kSchema = {
    {"scene",
     {"name", "width", "height", "max_depth", "camera", "background", "ambient", "lights",
      "ambient_occlusion", "materials", "objects", "frames", "fps"}},
    {"camera",
     {"eye", "look_at", "up", "fov", "fov_between", "handedness", "aperture", "focal_distance"}},
    {"light", {"position", "color", "radius", "edges", "samples"}},
    {"ambient_occlusion", {"samples", "distance", "color", "direct_scale"}},
    {"material",
     {"name", "color", "checker", "ambient", "diffuse", "specular", "shininess", "reflection",
      "transmission", "ior", "fresnel", "image"}},
    {"checker", {"color", "cell"}},
    {"image", {"file", "transform"}},
    {"sphere", {"type", "center", "radius", "material", "inside_only", "animate"}},
    {"cylinder", {"type", "base", "apex", "radius", "material", "inside_only", "animate"}},
    {"cone",
     {"type", "base", "base_radius", "apex", "apex_radius", "material", "inside_only", "animate"}},
    {"mesh",
     {"type", "name", "vertices", "normals", "faces", "material", "face_materials", "animate"}},
    {"polygon", {"type", "name", "vertices", "normals", "material", "animate"}},
    {"include", {"type", "file", "transform", "lights", "animate"}},
    {"transform", {"translate", "scale", "rotate", "matrix"}},
    {"rotate", {"axis", "degrees"}},
    {"animate", {"translate", "rotate", "scale"}},
    {"track", {"interpolation", "keys", "axis"}},
    {"key", {"frame", "value"}},
};

const std::vector<std::string>& KeysOf(std::string_view kind) {
  for (const auto& k : kSchema)
    if (k.kind == kind) return k.keys;
  static const std::vector<std::string> none;
  return none;
}

const std::vector<std::string> kObjectTypes = {"sphere", "cylinder", "cone",
                                               "mesh",   "polygon",  "include"};

class Loader {
 public:
  Loader(const std::string& path, const std::string& text, const JsonDocument& doc,
         SceneFiles& files, std::set<std::string>* used, Animation* animation)
      : path_(path), text_(text), doc_(doc), files_(files), used_(used), animation_(animation) {}

  Scene Load();

 private:
  // The members of one JSON object, looked up by key.
  class Members {
   public:
    Members(const Loader& l, uint32_t node, std::string_view what) : l_(l), node_(node) {
      l.Expect(node, JsonKind::kObject, what);
      std::map<std::string_view, uint32_t> seen;
      for (uint32_t i = node + 1; i < l.doc_.nodes[node].end; i = l.doc_.nodes[i + 1].end) {
        const std::string_view key = l.Str(i);
        const auto [it, fresh] = seen.emplace(key, i);
        if (!fresh)
          l.Fail(i, "duplicate key " + Quoted(key) + " (first at " + l.LineCol(it->second) + ")");
        members_.emplace_back(i, i + 1);
      }
    }

    // Rejects every key `kind` does not have; later lookups are recorded as `kind.key`.
    void Check(std::string_view kind) {
      kind_ = kind;
      const auto& keys = KeysOf(kind);
      for (const auto& [k, v] : members_) {
        const std::string_view key = l_.Str(k);
        if (key == "comment") {
          l_.Expect(v, JsonKind::kString, "'comment'");
          l_.Record("*.comment");
          continue;
        }
        if (std::find(keys.begin(), keys.end(), key) == keys.end())
          l_.Fail(k, "unknown key " + Quoted(key) + " in " + std::string(kind) +
                         Suggest(key, keys) + " (known: " + Join(keys) + ")");
      }
    }

    std::optional<uint32_t> Get(std::string_view key) const {
      for (const auto& [k, v] : members_)
        if (l_.Str(k) == key) {
          if (!kind_.empty()) l_.Record(kind_ + "." + std::string(key));
          return v;
        }
      return std::nullopt;
    }

    uint32_t Require(std::string_view key) const {
      if (auto v = Get(key)) return *v;
      l_.Fail(node_, (kind_.empty() ? std::string("object") : kind_) + ": missing required key " +
                         Quoted(key));
    }

    // Key nodes other than comments, in document order.
    std::vector<uint32_t> Keys() const {
      std::vector<uint32_t> out;
      for (const auto& [k, v] : members_)
        if (l_.Str(k) != "comment") out.push_back(k);
      return out;
    }

    uint32_t node() const { return node_; }

   private:
    const Loader& l_;
    uint32_t node_;
    std::string kind_;
    std::vector<std::pair<uint32_t, uint32_t>> members_;  // key node, value node
  };

  // ---- locations and errors ----

  FileLoc Loc(uint32_t node) const {
    const uint64_t offset = std::min<uint64_t>(doc_.nodes[node].offset, text_.size());
    return JsonLocation(path_, text_, offset);
  }

 public:
 private:
  std::string LineCol(uint32_t node) const {
    const FileLoc loc = Loc(node);
    return std::to_string(loc.line) + ":" + std::to_string(loc.column);
  }

  [[noreturn]] void Fail(uint32_t node, const std::string& message) const {
    throw InputError(Loc(node), message);
  }

  void Record(const std::string& key) const {
    if (used_) used_->insert(key);
  }

  const JsonNode& N(uint32_t node) const { return doc_.nodes[node]; }
  std::string_view Str(uint32_t node) const { return doc_.strings[N(node).aux]; }

  // The value as written, for messages.
  std::string Source(uint32_t node) const {
    const JsonNode& n = N(node);
    if (n.kind == JsonKind::kNumber) {
      size_t end = n.offset;
      while (end < text_.size() && IsJsonNumberChar(text_[end]) && end - n.offset < 40) ++end;
      return text_.substr(n.offset, end - n.offset);
    }
    if (n.kind == JsonKind::kString) return Quoted(Str(node));
    return KindName(n.kind);
  }

  void Expect(uint32_t node, JsonKind kind, std::string_view what) const {
    if (N(node).kind != kind)
      Fail(node, std::string(what) + ": expected " + KindName(kind) + ", found " +
                     KindName(N(node).kind));
  }

  template <class F>
  void ForEach(uint32_t array, F&& f) const {
    size_t index = 0;
    for (uint32_t i = array + 1; i < N(array).end; i = N(i).end) f(i, index++);
  }

  // ---- values ----

  float Float(uint32_t node, const std::string& what, const Range& range = kAny) const {
    Expect(node, JsonKind::kNumber, what);
    const float v = N(node).number_f;
    if (!std::isfinite(v))
      Fail(node, what + ": " + Source(node) + " is out of range of a 32-bit float");
    if (!range.Contains(v))
      Fail(node, what + " must be " + range.Describe() + ", not " + Source(node));
    return v;
  }

  double Double(uint32_t node, const std::string& what) const {
    Expect(node, JsonKind::kNumber, what);
    return N(node).number;
  }

  int Int(uint32_t node, const std::string& what, int lo, int hi) const {
    Expect(node, JsonKind::kNumber, what);
    const double v = N(node).number;
    if (!N(node).integer) Fail(node, what + ": expected an integer, found " + Source(node));
    if (v < lo || v > hi)
      Fail(node, what + " must be from " + std::to_string(lo) + " to " + std::to_string(hi) +
                     ", not " + Source(node));
    return static_cast<int>(v);
  }

  bool Bool(uint32_t node, const std::string& what) const {
    Expect(node, JsonKind::kBool, what);
    return N(node).number != 0;
  }

  std::string String(uint32_t node, const std::string& what) const {
    Expect(node, JsonKind::kString, what);
    return std::string(Str(node));
  }

  // A string that must be one of `choices`.
  std::string Choice(uint32_t node, const std::string& what,
                     const std::vector<std::string>& choices) const {
    const std::string s = String(node, what);
    if (std::find(choices.begin(), choices.end(), s) == choices.end())
      Fail(node, what + ": unknown value " + Quoted(s) + Suggest(s, choices) +
                     " (expected one of: " + Join(choices) + ")");
    return s;
  }

  void ExpectCount(uint32_t node, const std::string& what, size_t count, const char* of) const {
    Expect(node, JsonKind::kArray, what);
    if (N(node).aux != count)
      Fail(node, what + ": expected an array of " + std::to_string(count) + " " + of + ", found " +
                     std::to_string(N(node).aux) + " element" + (N(node).aux == 1 ? "" : "s"));
  }

  Vec3f Vec3(uint32_t node, const std::string& what, const Range& range = kAny) const {
    if (N(node).kind != JsonKind::kArray)
      Fail(node, what + ": expected an array of 3 numbers, found " + KindName(N(node).kind));
    ExpectCount(node, what, 3, "numbers");
    float v[3];
    ForEach(node, [&](uint32_t e, size_t i) {
      v[i] = Float(e, what + "[" + std::to_string(i) + "]", range);
    });
    return Vec3f(v[0], v[1], v[2]);
  }

  // A grey level or an array of 3 channels.
  RGB Color(uint32_t node, const std::string& what, const Range& range) const {
    if (N(node).kind == JsonKind::kNumber) return RGB(Float(node, what, range));
    if (N(node).kind != JsonKind::kArray)
      Fail(node,
           what + ": expected a number or an array of 3 numbers, found " + KindName(N(node).kind));
    const Vec3f v = Vec3(node, what, range);
    return RGB(v.x, v.y, v.z);
  }

  std::vector<Vec3f> Points(uint32_t node, const std::string& what) const {
    Expect(node, JsonKind::kArray, what);
    std::vector<Vec3f> out;
    out.reserve(N(node).aux);  // no more than the input holds: each element is a node
    ForEach(node, [&](uint32_t e, size_t i) {
      out.push_back(Vec3(e, what + "[" + std::to_string(i) + "]"));
    });
    return out;
  }

  MaterialId MaterialRef(uint32_t node, const std::string& what) const {
    const std::string name = String(node, what);
    auto it = material_ids_.find(name);
    if (it == material_ids_.end()) {
      std::vector<std::string> names;
      for (const auto& [n, id] : material_ids_) names.push_back(n);
      Fail(node,
           "unknown material " + Quoted(name) + Suggest(name, names) +
               (names.empty() ? " (no materials are defined)" : " (defined: " + Join(names) + ")"));
    }
    return it->second;
  }

  // ---- parts of the scene ----

  Camera ReadCamera(uint32_t node) const;
  // A vector, or a track of them (whose frame-1 value is returned, the track kept).
  Vec3f AnimatedVec3(uint32_t node, const std::string& what, TrackTarget target, int index) const;
  // Reads the track at `node` into the animation; `what` names it in messages.
  const Track& ReadTrack(uint32_t node, const std::string& what, TrackTarget target,
                         int index) const;
  Vec3f KeyValue(uint32_t node, const std::string& what, TrackTarget target) const;
  void ReadAnimate(uint32_t node, const ObjectSpan& span) const;
  void CheckCameraFrames(uint32_t node, const Camera& base) const;
  // Fails at the track or 'animate' that takes a light or object out of range at some frame.
  void CheckFramesInRange(const Scene& scene) const;
  Light ReadLight(uint32_t node, int index) const;
  AmbientOcclusion ReadOcclusion(uint32_t node) const;
  Material ReadMaterial(uint32_t node, Scene& scene) const;
  void ReadImage(uint32_t node, Material& mat, Scene& scene) const;
  void ReadObject(uint32_t node, Scene& scene) const;
  void ReadMesh(const Members& m, Scene& scene) const;
  void ReadPolygon(const Members& m, Scene& scene) const;
  void ReadInclude(const Members& m, Scene& scene) const;
  Transform ReadTransform(uint32_t node) const;
  Transform ReadTransformStep(uint32_t node) const;
  // Fails at `node` unless the points are a planar, convex polygon of non-zero area.
  void CheckPolygon(uint32_t node, const std::vector<Vec3f>& p, const uint32_t* index, size_t n,
                    const std::string& what) const;

  const std::string& path_;
  const std::string& text_;
  const JsonDocument& doc_;
  SceneFiles& files_;
  std::set<std::string>* used_;
  Animation* animation_;
  std::map<std::string, MaterialId> material_ids_;
  // Where each of animation_'s tracks and animated objects was read, for messages.
  mutable std::vector<uint32_t> track_nodes_, animate_nodes_;
};

Camera Loader::ReadCamera(uint32_t node) const {
  Members m(*this, node, "'camera'");
  m.Check("camera");
  Camera c;
  const uint32_t eye = m.Require("eye");
  c.eye = AnimatedVec3(eye, "eye", TrackTarget::kEye, 0);
  if (!WithinCoordinateRange(c.eye)) Fail(eye, "camera 'eye' lies" + std::string(kBeyondRange));
  const uint32_t look_at = m.Require("look_at");
  c.look_at = AnimatedVec3(look_at, "look_at", TrackTarget::kLookAt, 0);
  if (!WithinCoordinateRange(c.look_at))
    Fail(look_at, "camera 'look_at' lies" + std::string(kBeyondRange));
  if (Length(c.look_at - c.eye) == 0) Fail(look_at, "camera 'look_at' equals 'eye'");
  const auto up = m.Get("up");
  if (up) c.up = AnimatedVec3(*up, "up", TrackTarget::kUp, 0);
  if (!(Length(Cross(c.look_at - c.eye, c.up)) > 0))
    Fail(up ? *up : node,
         up ? "camera 'up' is zero or parallel to the view direction"
            : "camera: the default 'up' [0, 1, 0] is parallel to the view direction; give 'up'");
  if (auto v = m.Get("fov")) {
    if (N(*v).kind == JsonKind::kObject)
      c.fov_degrees = ReadTrack(*v, "fov", TrackTarget::kFov, 0).keys.front().value.x;
    else
      c.fov_degrees = Float(*v, "fov", Range{0, 180, true, true});
  }
  if (auto v = m.Get("fov_between"))
    c.fov_between_pixel_centres =
        Choice(*v, "fov_between", {"edges", "pixel_centres", "pixel_centers"}) != "edges";
  if (auto v = m.Get("handedness"))
    c.left_handed = Choice(*v, "handedness", {"left", "right"}) == "left";
  if (auto v = m.Get("aperture")) c.aperture = Float(*v, "aperture", kNonNegative);
  if (auto v = m.Get("focal_distance")) {
    if (!(c.aperture > 0)) Fail(*v, "camera 'focal_distance' needs an 'aperture' above 0");
    c.focal_distance = Float(*v, "focal_distance", kPositive);
  } else if (c.aperture > 0) {
    c.focal_distance = Length(c.look_at - c.eye);  // in focus at what it looks at
  }
  CheckCameraFrames(node, c);
  return c;
}

AmbientOcclusion Loader::ReadOcclusion(uint32_t node) const {
  Members m(*this, node, "'ambient_occlusion'");
  m.Check("ambient_occlusion");
  AmbientOcclusion o;
  o.samples =
      Int(m.Require("samples"), "ambient_occlusion 'samples'", 0, AmbientOcclusion::kMaxSamples);
  if (auto v = m.Get("distance")) o.distance = Float(*v, "ambient_occlusion 'distance'", kPositive);
  if (auto v = m.Get("color")) o.color = Color(*v, "ambient_occlusion 'color'", kBrightness);
  if (auto v = m.Get("direct_scale"))
    o.direct_scale = Float(*v, "ambient_occlusion 'direct_scale'", kBrightness);
  return o;
}

Vec3f Loader::AnimatedVec3(uint32_t node, const std::string& what, TrackTarget target,
                           int index) const {
  if (N(node).kind != JsonKind::kObject) return Vec3(node, what);
  return ReadTrack(node, what, target, index).ValueAt(1);
}

Vec3f Loader::KeyValue(uint32_t node, const std::string& what, TrackTarget target) const {
  switch (target) {
    case TrackTarget::kFov:
      return Vec3f(Float(node, what, Range{0, 180, true, true}), 0, 0);
    case TrackTarget::kRotate:
      return Vec3f(Float(node, what), 0, 0);
    case TrackTarget::kScale:
      return Vec3f(Float(node, what, kPositive), 0, 0);
    default:
      return Vec3(node, what);
  }
}

const Track& Loader::ReadTrack(uint32_t node, const std::string& what, TrackTarget target,
                               int index) const {
  Members m(*this, node, what);
  m.Check("track");
  if (!animation_->animated())
    Fail(node, what + ": a track needs the scene's 'frames' (how many frames the animation has)");
  Track t;
  t.target = target;
  t.index = index;
  if (auto v = m.Get("interpolation"))
    t.curve = Choice(*v, "interpolation", {"linear", "catmull-rom"}) == "linear"
                  ? TrackCurve::kLinear
                  : TrackCurve::kCatmullRom;
  const auto axis = m.Get("axis");
  if (axis && target != TrackTarget::kRotate)
    Fail(*axis, what + ": only a 'rotate' track has an 'axis'");
  if (target == TrackTarget::kRotate) {
    const uint32_t a = m.Require("axis");
    t.axis = Vec3(a, "axis");
    if (Length(t.axis) == 0) Fail(a, "rotation axis of zero length");
  }
  const uint32_t keys = m.Require("keys");
  Expect(keys, JsonKind::kArray, what + " keys");
  if (N(keys).aux == 0) Fail(keys, what + ": a track needs at least one key");
  ForEach(keys, [&](uint32_t k, size_t i) {
    Members key(*this, k, "key");
    key.Check("key");
    const uint32_t frame = key.Require("frame");
    Keyframe f;
    f.frame = Int(frame, "frame", 1, animation_->frames);
    if (i > 0 && f.frame <= t.keys.back().frame)
      Fail(frame, "keyframes out of order: frame " + std::to_string(f.frame) + " after frame " +
                      std::to_string(t.keys.back().frame) + " (frames must increase)");
    f.value = KeyValue(key.Require("value"), what + " value", target);
    t.keys.push_back(f);
  });
  animation_->tracks.push_back(std::move(t));
  track_nodes_.push_back(node);
  return animation_->tracks.back();
}

void Loader::CheckCameraFrames(uint32_t node, const Camera& base) const {
  for (int f = 2; f <= animation_->frames; ++f) {
    try {
      CameraAtFrame(base, *animation_, f);
    } catch (const InputError& e) {
      Fail(node, e.what());
    }
  }
}

void Loader::ReadAnimate(uint32_t node, const ObjectSpan& span) const {
  Members m(*this, node, "'animate'");
  const std::vector<uint32_t> keys = m.Keys();
  const auto& tracks = KeysOf("animate");
  for (uint32_t k : keys)
    if (std::find(tracks.begin(), tracks.end(), Str(k)) == tracks.end())
      Fail(k, "unknown track " + Quoted(Str(k)) + Suggest(Str(k), tracks) +
                  " (an object's tracks: " + Join(tracks) + ")");
  m.Check("animate");
  if (keys.empty()) Fail(node, "'animate' needs a track: " + Join(tracks));
  const int index = static_cast<int>(animation_->objects.size());
  if (auto v = m.Get("translate")) ReadTrack(*v, "translate", TrackTarget::kTranslate, index);
  if (auto v = m.Get("rotate")) ReadTrack(*v, "rotate", TrackTarget::kRotate, index);
  if (auto v = m.Get("scale")) {
    const Track& t = ReadTrack(*v, "scale", TrackTarget::kScale, index);
    for (int f = 1; f <= animation_->frames; ++f)
      if (!(t.ValueAt(f).x > 0))
        Fail(*v, "scale: the curve through the keys is not positive at frame " + std::to_string(f));
  }
  animation_->objects.push_back(span);
  animate_nodes_.push_back(node);
}

void Loader::CheckFramesInRange(const Scene& scene) const {
  for (size_t i = 0; i < animation_->tracks.size(); ++i) {
    const Track& t = animation_->tracks[i];
    if (t.target != TrackTarget::kLightPosition) continue;
    for (int f = 1; f <= animation_->frames; ++f)
      if (!WithinCoordinateRange(t.ValueAt(f)))
        Fail(track_nodes_[i],
             "frame " + std::to_string(f) + ": light 'position' lies" + std::string(kBeyondRange));
  }
  const std::vector<int> first = FirstFramesBeyondRange(scene, *animation_);
  for (size_t o = 0; o < first.size(); ++o)
    if (first[o] > 0)
      Fail(animate_nodes_[o],
           "frame " + std::to_string(first[o]) + ": the object moves" + std::string(kBeyondRange));
}

Light Loader::ReadLight(uint32_t node, int index) const {
  Members m(*this, node, "light");
  m.Check("light");
  Light l;
  const uint32_t position = m.Require("position");
  l.position = AnimatedVec3(position, "position", TrackTarget::kLightPosition, index);
  if (!WithinCoordinateRange(l.position))
    Fail(position, "light 'position' lies" + std::string(kBeyondRange));
  if (auto v = m.Get("color")) l.color = Color(*v, "color", kBrightness);
  const auto radius = m.Get("radius"), edges = m.Get("edges");
  if (radius && edges)
    Fail(*edges, "a light has a 'radius' (a sphere) or 'edges' (a quad), not both");
  if (radius) {
    l.kind = LightKind::kSphere;
    l.radius = Float(*radius, "light 'radius'", kPositive);
    if (!BallWithinRange(l.position, l.radius))
      Fail(*radius, "light 'radius' reaches" + std::string(kBeyondRange));
  }
  if (edges) {
    const std::vector<Vec3f> e = Points(*edges, "light 'edges'");
    if (e.size() != 2)
      Fail(*edges, "light 'edges': expected 2 vectors, found " + std::to_string(e.size()));
    if (!(Length(Cross(e[0], e[1])) > 0)) Fail(*edges, "light 'edges' are parallel or zero");
    l.kind = LightKind::kQuad;
    l.edge1 = e[0];
    l.edge2 = e[1];
    if (!WithinCoordinateRange(l.position + e[0]) || !WithinCoordinateRange(l.position + e[1]))
      Fail(*edges, "light 'edges' reach" + std::string(kBeyondRange));
  }
  if (auto v = m.Get("samples")) {
    if (!l.Area()) Fail(*v, "light 'samples' needs a 'radius' or 'edges'");
    l.samples = Int(*v, "light 'samples'", 1, Light::kMaxSamples);
  } else if (l.Area()) {
    l.samples = 16;
  }
  return l;
}

Material Loader::ReadMaterial(uint32_t node, Scene& scene) const {
  Members m(*this, node, "material");
  m.Check("material");
  Material mat;
  const uint32_t name = m.Require("name");
  mat.name = String(name, "name");
  if (mat.name.empty()) Fail(name, "material name is empty");
  if (auto v = m.Get("color")) mat.pigment.color = Color(*v, "color", kBrightness);
  if (auto v = m.Get("checker")) {
    Members c(*this, *v, "'checker'");
    c.Check("checker");
    mat.pigment.checker_other = Color(c.Require("color"), "color", kBrightness);
    if (auto cell = c.Get("cell")) mat.pigment.cell = Float(*cell, "cell", kPositive);
  }
  if (auto v = m.Get("ambient")) mat.ambient = Float(*v, "ambient", kBrightness);
  if (auto v = m.Get("diffuse")) mat.diffuse = Float(*v, "diffuse", kBrightness);
  if (auto v = m.Get("specular")) mat.specular = Float(*v, "specular", kBrightness);
  if (auto v = m.Get("shininess")) mat.shininess = Float(*v, "shininess", kNonNegative);
  if (auto v = m.Get("reflection")) mat.reflection = Color(*v, "reflection", kUnit);
  if (auto v = m.Get("transmission")) mat.transmission = Color(*v, "transmission", kUnit);
  if (auto v = m.Get("ior")) mat.ior = Float(*v, "ior", kPositive);
  if (auto v = m.Get("fresnel")) mat.fresnel = Bool(*v, "fresnel");
  if (auto v = m.Get("image")) ReadImage(*v, mat, scene);
  return mat;
}

// An image pigment: the file beside the scene, decoded into scene.textures, and the
// inverse of its placement.
void Loader::ReadImage(uint32_t node, Material& mat, Scene& scene) const {
  Members m(*this, node, "'image'");
  m.Check("image");
  if (mat.pigment.checker_other) Fail(node, "a material has an 'image' or a 'checker', not both");
  const uint32_t file = m.Require("file");
  const std::string rel = String(file, "file");
  const std::filesystem::path dir = std::filesystem::path(path_).parent_path();
  const std::string resolved =
      std::filesystem::path(rel).is_absolute() || dir.empty() ? rel : (dir / rel).string();
  const std::string where = Loc(file).ToString();
  int64_t used = 0;
  for (const Texture& t : scene.textures) used += int64_t{t.width} * t.height;
  scene.textures.push_back(
      DecodeTexture(files_.Read(resolved, where), resolved, where, kMaxSceneTextureTexels - used));
  mat.pigment.image = static_cast<int32_t>(scene.textures.size() - 1);
  const auto transform = m.Get("transform");
  if (!transform) return;
  const std::optional<Transform> inverse = ReadTransform(*transform).Inverse();
  if (!inverse) Fail(*transform, "image transform is singular (it flattens the image)");
  for (int row = 0; row < 2; ++row)
    for (int col = 0; col < 4; ++col)
      mat.pigment.image_from_world[4 * row + col] = static_cast<float>(inverse->m[row][col]);
}

void Loader::CheckPolygon(uint32_t node, const std::vector<Vec3f>& p, const uint32_t* index,
                          size_t n, const std::string& what) const {
  auto at = [&](size_t i) -> const Vec3f& { return p[index ? index[i % n] : i % n]; };
  // Newell's normal: the area vector of the polygon, robust for any planar polygon.
  double nx = 0, ny = 0, nz = 0, extent = 0;
  for (size_t i = 0; i < n; ++i) {
    const Vec3f& a = at(i);
    const Vec3f& b = at(i + 1);
    nx += (static_cast<double>(a.y) - b.y) * (static_cast<double>(a.z) + b.z);
    ny += (static_cast<double>(a.z) - b.z) * (static_cast<double>(a.x) + b.x);
    nz += (static_cast<double>(a.x) - b.x) * (static_cast<double>(a.y) + b.y);
    extent = std::max(extent, static_cast<double>(Length(a - at(0))));
  }
  const double len = std::sqrt(nx * nx + ny * ny + nz * nz);
  if (!(len > 0)) Fail(node, what + " has no area");
  nx /= len, ny /= len, nz /= len;
  for (size_t i = 0; i < n; ++i) {
    const Vec3f d = at(i) - at(0);
    if (std::abs(d.x * nx + d.y * ny + d.z * nz) > 1e-4 * extent)
      Fail(node, what + " is not planar");
    const Vec3f e1 = at(i + 1) - at(i), e2 = at(i + 2) - at(i + 1);
    const Vec3f turn = Cross(e1, e2);
    if (turn.x * nx + turn.y * ny + turn.z * nz < -1e-6 * Length(e1) * Length(e2))
      Fail(node, what + " is not convex");
  }
}

void Loader::ReadMesh(const Members& m, Scene& scene) const {
  TriangleMesh mesh;
  if (auto v = m.Get("name")) mesh.name = String(*v, "name");
  mesh.positions = Points(m.Require("vertices"), "vertices");
  const auto nverts = mesh.positions.size();
  if (auto v = m.Get("normals")) {
    mesh.normals = Points(*v, "normals");
    if (mesh.normals.size() != nverts)
      Fail(*v, "'normals' has " + std::to_string(mesh.normals.size()) + " entries for " +
                   std::to_string(nverts) + " vertices; give one normal per vertex");
    ForEach(*v, [&](uint32_t e, size_t i) {
      if (Length(mesh.normals[i]) == 0) Fail(e, "normal of zero length");
    });
  }
  const uint32_t faces = m.Require("faces");
  Expect(faces, JsonKind::kArray, "faces");
  std::vector<uint32_t> triangles_per_face;
  triangles_per_face.reserve(N(faces).aux);
  std::vector<uint32_t> face;
  size_t degenerate = 0;
  uint32_t first_degenerate = 0;
  ForEach(faces, [&](uint32_t f, size_t fi) {
    const std::string what = "faces[" + std::to_string(fi) + "]";
    Expect(f, JsonKind::kArray, what);
    if (N(f).aux < 3) Fail(f, what + ": a face needs at least 3 vertex indices");
    face.clear();
    ForEach(f, [&](uint32_t e, size_t) {
      const double limit = static_cast<double>(nverts) - 1;
      Expect(e, JsonKind::kNumber, what);
      if (!N(e).integer || N(e).number < 0 || N(e).number > limit)
        Fail(e,
             what + ": vertex index " + Source(e) + " is not an integer from 0 to " +
                 (nverts == 0 ? std::string("-1 (there are no vertices)") : FormatNumber(limit)));
      face.push_back(static_cast<uint32_t>(N(e).number));
    });
    if (face.size() > 3) CheckPolygon(f, mesh.positions, face.data(), face.size(), what);
    if (face.size() == 3 &&
        ZeroArea(mesh.positions[face[0]], mesh.positions[face[1]], mesh.positions[face[2]])) {
      // As the OBJ and NFF readers do: left out, and said once for the mesh.
      if (files_.strict())
        Fail(f, what + " has no area (its corners lie on one line; an error with --strict)");
      if (degenerate++ == 0) first_degenerate = f;
      triangles_per_face.push_back(0);
      return;
    }
    for (size_t k = 1; k + 1 < face.size(); ++k)
      mesh.indices.insert(mesh.indices.end(), {face[0], face[k], face[k + 1]});
    triangles_per_face.push_back(static_cast<uint32_t>(face.size() - 2));
  });
  if (degenerate > 0)
    std::fprintf(
        stderr,
        "warning: %s: skipped %zu triangle%s of zero area in the mesh (this is the first)\n",
        Loc(first_degenerate).ToString().c_str(), degenerate, degenerate == 1 ? "" : "s");
  const auto material = m.Get("material");
  const auto face_materials = m.Get("face_materials");
  if (material.has_value() == face_materials.has_value())
    Fail(material ? *face_materials : m.node(), "mesh: give either 'material' or 'face_materials'");
  if (material) mesh.material = MaterialRef(*material, "material");
  if (face_materials) {
    Expect(*face_materials, JsonKind::kArray, "face_materials");
    if (N(*face_materials).aux != triangles_per_face.size())
      Fail(*face_materials, "'face_materials' has " + std::to_string(N(*face_materials).aux) +
                                " entries for " + std::to_string(triangles_per_face.size()) +
                                " faces; give one material per face");
    ForEach(*face_materials, [&](uint32_t e, size_t i) {
      const MaterialId id = MaterialRef(e, "face_materials[" + std::to_string(i) + "]");
      mesh.face_materials.insert(mesh.face_materials.end(), triangles_per_face[i], id);
    });
  }
  scene.meshes.push_back(std::move(mesh));
}

void Loader::ReadPolygon(const Members& m, Scene& scene) const {
  TriangleMesh mesh;
  if (auto v = m.Get("name")) mesh.name = String(*v, "name");
  const uint32_t vertices = m.Require("vertices");
  mesh.positions = Points(vertices, "vertices");
  const size_t n = mesh.positions.size();
  if (n < 3) Fail(vertices, "a polygon needs at least 3 vertices, found " + std::to_string(n));
  CheckPolygon(vertices, mesh.positions, nullptr, n, "polygon");
  if (auto v = m.Get("normals")) {
    mesh.normals = Points(*v, "normals");
    if (mesh.normals.size() != n)
      Fail(*v, "'normals' has " + std::to_string(mesh.normals.size()) + " entries for " +
                   std::to_string(n) + " vertices; give one normal per vertex");
    ForEach(*v, [&](uint32_t e, size_t i) {
      if (Length(mesh.normals[i]) == 0) Fail(e, "normal of zero length");
    });
  }
  // A fan from the first vertex, as the built-in scenes split their quads.
  for (uint32_t k = 1; k + 1 < n; ++k) mesh.indices.insert(mesh.indices.end(), {0, k, k + 1});
  mesh.material = MaterialRef(m.Require("material"), "material");
  scene.meshes.push_back(std::move(mesh));
}

Transform Loader::ReadTransformStep(uint32_t node) const {
  Members m(*this, node, "transform step");
  m.Check("transform");
  const std::vector<uint32_t> keys = m.Keys();
  if (keys.empty()) Fail(node, "a transform step needs one of: " + Join(KeysOf("transform")));
  if (keys.size() > 1)
    Fail(keys[1], "one operation per transform step: put " + Quoted(Str(keys[1])) +
                      " in a step of its own (steps apply in array order)");
  if (auto v = m.Get("translate")) return Transform::Translate(Vec3(*v, "translate"));
  if (auto v = m.Get("scale")) {
    Vec3f s;
    if (N(*v).kind == JsonKind::kNumber) {
      const float f = Float(*v, "scale");
      s = Vec3f(f, f, f);
    } else {
      s = Vec3(*v, "scale");
    }
    if (s.x == 0 || s.y == 0 || s.z == 0) Fail(*v, "scale by zero flattens the model");
    return N(*v).kind == JsonKind::kNumber ? Transform::Scale(s.x) : Transform::Scale(s);
  }
  if (auto v = m.Get("rotate")) {
    Members r(*this, *v, "'rotate'");
    r.Check("rotate");
    const uint32_t axis_node = r.Require("axis");
    const Vec3f axis = Vec3(axis_node, "axis");
    if (Length(axis) == 0) Fail(axis_node, "rotation axis of zero length");
    return Transform::Rotate(axis, Float(r.Require("degrees"), "degrees"));
  }
  const uint32_t matrix = *m.Get("matrix");
  Expect(matrix, JsonKind::kArray, "matrix");
  if (N(matrix).aux != 3 && N(matrix).aux != 4)
    Fail(matrix, "matrix: expected 3 or 4 rows of 4 numbers, found " +
                     std::to_string(N(matrix).aux) + " rows");
  std::array<double, 16> v = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1};
  ForEach(matrix, [&](uint32_t row, size_t r) {
    ExpectCount(row, "matrix row " + std::to_string(r + 1), 4, "numbers");
    ForEach(row, [&](uint32_t e, size_t c) {
      v[4 * r + c] = Double(e, "matrix");
      if (r == 3 && v[4 * r + c] != (c == 3 ? 1 : 0))
        Fail(e, "matrix: the last row of an affine transform is [0, 0, 0, 1]");
    });
  });
  const Transform t = Transform::FromRowMajor(v);
  if (t.Determinant() == 0) Fail(matrix, "matrix is singular");
  return t;
}

Transform Loader::ReadTransform(uint32_t node) const {
  if (N(node).kind == JsonKind::kObject) return ReadTransformStep(node);
  if (N(node).kind != JsonKind::kArray)
    Fail(node, std::string("transform: expected a step object or an array of steps, found ") +
                   KindName(N(node).kind));
  Transform t;
  ForEach(node, [&](uint32_t step, size_t) { t = ReadTransformStep(step) * t; });
  if (!t.IsFinite() || t.Determinant() == 0) Fail(node, "transform is singular or not finite");
  return t;
}

void Loader::ReadInclude(const Members& m, Scene& scene) const {
  const uint32_t file = m.Require("file");
  const std::string rel = String(file, "file");
  std::string ext = std::filesystem::path(rel).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (ext != ".nff" && ext != ".obj")
    Fail(file, "include: expected a .nff or .obj file, not " + Quoted(rel));
  const std::filesystem::path dir = std::filesystem::path(path_).parent_path();
  const std::string resolved =
      std::filesystem::path(rel).is_absolute() || dir.empty() ? rel : (dir / rel).string();
  // Read here first, so that a missing file is reported where it was named.
  files_.Read(resolved, Loc(file).ToString());
  const Scene part = ImportMeshFile(resolved, files_);

  Transform t;
  const auto transform = m.Get("transform");
  if (transform) t = ReadTransform(*transform);
  bool lights = false;
  if (auto v = m.Get("lights")) lights = Bool(*v, "lights");
  try {
    AppendScene(scene, part, t);
    if (lights) AppendLights(scene, part, t);
  } catch (const InputError& e) {
    Fail(transform ? *transform : m.node(), e.what());
  }
}

void Loader::ReadObject(uint32_t node, Scene& scene) const {
  Members m(*this, node, "object");
  const uint32_t type_node = m.Require("type");
  const std::string type = Choice(type_node, "type", kObjectTypes);
  m.Check(type);
  m.Get("type");  // recorded as used
  const ObjectSpan before{static_cast<uint32_t>(scene.spheres.size()), 0,
                          static_cast<uint32_t>(scene.cones.size()),   0,
                          static_cast<uint32_t>(scene.meshes.size()),  0};
  auto inside_only = [&]() {
    const auto v = m.Get("inside_only");
    return v ? Bool(*v, "inside_only") : false;
  };
  if (type == "sphere") {
    Sphere s;
    s.center = Vec3(m.Require("center"), "center");
    s.radius = Float(m.Require("radius"), "radius", kPositive);
    s.material = MaterialRef(m.Require("material"), "material");
    s.inside_only = inside_only();
    scene.spheres.push_back(s);
  } else if (type == "cylinder" || type == "cone") {
    Cone c;
    c.base = Vec3(m.Require("base"), "base");
    const uint32_t apex = m.Require("apex");
    c.apex = Vec3(apex, "apex");
    if (Length(c.apex - c.base) == 0) Fail(apex, type + ": 'apex' equals 'base'");
    if (type == "cylinder") {
      c.base_radius = c.apex_radius = Float(m.Require("radius"), "radius", kPositive);
    } else {
      c.base_radius = Float(m.Require("base_radius"), "base_radius", kNonNegative);
      const uint32_t apex_radius = m.Require("apex_radius");
      c.apex_radius = Float(apex_radius, "apex_radius", kNonNegative);
      if (c.base_radius == 0 && c.apex_radius == 0) Fail(apex_radius, "cone: both radii are 0");
    }
    const std::string flat = ConeTooFlat(c.base, c.apex, c.base_radius, c.apex_radius);
    if (!flat.empty()) Fail(apex, type + ": " + flat);
    c.material = MaterialRef(m.Require("material"), "material");
    c.inside_only = inside_only();
    scene.cones.push_back(c);
  } else if (type == "mesh") {
    ReadMesh(m, scene);
  } else if (type == "polygon") {
    ReadPolygon(m, scene);
  } else {
    ReadInclude(m, scene);
  }
  const std::string outside =
      FirstOutOfRange(scene, before.sphere_begin, before.cone_begin, before.mesh_begin);
  if (!outside.empty())
    Fail(node, (type == "include" ? "include: " + outside : type) + " reaches" + kBeyondRange);
  if (auto v = m.Get("animate")) {
    ObjectSpan span = before;
    span.sphere_end = static_cast<uint32_t>(scene.spheres.size());
    span.cone_end = static_cast<uint32_t>(scene.cones.size());
    span.mesh_end = static_cast<uint32_t>(scene.meshes.size());
    ReadAnimate(*v, span);
  }
}

Scene Loader::Load() {
  Scene s;
  s.name = std::filesystem::path(path_).stem().string();
  if (N(0).kind != JsonKind::kObject)
    Fail(0, std::string("a scene file holds one JSON object, not ") + KindName(N(0).kind));
  Members top(*this, 0, "scene");
  top.Check("scene");
  if (auto v = top.Get("name")) s.name = String(*v, "name");
  if (auto v = top.Get("width")) s.width = Int(*v, "width", 1, 32768);
  if (auto v = top.Get("height")) s.height = Int(*v, "height", 1, 32768);
  if (auto v = top.Get("max_depth")) s.max_depth = Int(*v, "max_depth", 1, 64);
  if (auto v = top.Get("frames")) animation_->frames = Int(*v, "frames", 1, kMaxFrames);
  if (auto v = top.Get("fps")) {
    if (!animation_->animated()) Fail(*v, "'fps' needs 'frames'");
    animation_->fps = Float(*v, "fps", Range{0, 1000, true, false});
  }
  s.camera = ReadCamera(top.Require("camera"));
  if (auto v = top.Get("background")) s.background = Color(*v, "background", kBrightness);
  if (auto v = top.Get("ambient")) s.ambient = Color(*v, "ambient", kBrightness);
  if (auto v = top.Get("ambient_occlusion")) s.occlusion = ReadOcclusion(*v);
  if (auto v = top.Get("lights")) {
    Expect(*v, JsonKind::kArray, "lights");
    ForEach(*v,
            [&](uint32_t e, size_t i) { s.lights.push_back(ReadLight(e, static_cast<int>(i))); });
  }
  // Materials first, wherever the key stands, so objects may name any of them.
  if (auto v = top.Get("materials")) {
    Expect(*v, JsonKind::kArray, "materials");
    ForEach(*v, [&](uint32_t e, size_t) {
      Material mat = ReadMaterial(e, s);
      if (material_ids_.count(mat.name)) {
        Members m(*this, e, "material");
        Fail(*m.Get("name"), "duplicate material name " + Quoted(mat.name));
      }
      const std::string name = mat.name;
      material_ids_.emplace(name, s.AddMaterial(std::move(mat)));
    });
  }
  if (auto v = top.Get("objects")) {
    Expect(*v, JsonKind::kArray, "objects");
    ForEach(*v, [&](uint32_t e, size_t) { ReadObject(e, s); });
  }
  CheckFramesInRange(s);
  return s;
}

}  // namespace

const std::vector<JsonObjectKeys>& JsonSceneKeys() { return kSchema; }

Scene LoadJsonScene(const std::string& path, SceneFiles& files, std::set<std::string>* keys_used,
                    Animation* animation) {
  const std::string& text = files.Read(path);
  const JsonDocument doc = ParseJsonTree(path, text);
  Animation own;
  Loader loader(path, text, doc, files, keys_used, animation ? animation : &own);
  return loader.Load();
}

Scene LoadJsonScene(const std::string& path, SceneFiles& files, std::set<std::string>* keys_used) {
  return LoadJsonScene(path, files, keys_used, nullptr);
}

Scene LoadJsonScene(const std::string& path, SceneFiles& files) {
  return LoadJsonScene(path, files, nullptr);
}

}  // namespace rowtrace
