#include "scene/animation.h"

#include <cmath>
#include <type_traits>

#include "core/error.h"
#include "core/transform.h"
#include "core/wire_bytes.h"

namespace rowtrace {

namespace {

constexpr char kMagic[8] = {'R', 'T', 'A', 'N', 'I', 'M', 'A', '1'};

double Component(const Vec3f& v, int i) { return i == 0 ? v.x : (i == 1 ? v.y : v.z); }

// Catmull-Rom through p1 (t = 0) and p2 (t = 1), p0 and p3 being the neighbours.
double CatmullRom(double p0, double p1, double p2, double p3, double t) {
  const double t2 = t * t, t3 = t2 * t;
  return 0.5 * (2 * p1 + (p2 - p0) * t + (2 * p0 - 5 * p1 + 4 * p2 - p3) * t2 +
                (3 * p1 - p0 - 3 * p2 + p3) * t3);
}

void ApplyToObject(const ObjectSpan& span, const Transform& t, double scale, Scene* s) {
  const float k = static_cast<float>(scale);
  for (uint32_t i = span.sphere_begin; i < span.sphere_end; ++i) {
    s->spheres[i].center = t.Point(s->spheres[i].center);
    s->spheres[i].radius *= k;
  }
  for (uint32_t i = span.cone_begin; i < span.cone_end; ++i) {
    Cone& c = s->cones[i];
    c.base = t.Point(c.base);
    c.apex = t.Point(c.apex);
    c.base_radius *= k;
    c.apex_radius *= k;
  }
  for (uint32_t i = span.mesh_begin; i < span.mesh_end; ++i) {
    for (Vec3f& p : s->meshes[i].positions) p = t.Point(p);
    for (Vec3f& n : s->meshes[i].normals) n = t.Normal(n);
  }
}

Bounds3f BoundsOf(const Scene& s, const ObjectSpan& span) {
  Bounds3f b;
  auto ball = [&b](const Vec3f& c, float r) {
    b.Extend(c - Vec3f(r, r, r));
    b.Extend(c + Vec3f(r, r, r));
  };
  for (uint32_t i = span.sphere_begin; i < span.sphere_end; ++i)
    ball(s.spheres[i].center, s.spheres[i].radius);
  for (uint32_t i = span.cone_begin; i < span.cone_end; ++i) {
    ball(s.cones[i].base, s.cones[i].base_radius);
    ball(s.cones[i].apex, s.cones[i].apex_radius);
  }
  for (uint32_t i = span.mesh_begin; i < span.mesh_end; ++i)
    for (const Vec3f& p : s.meshes[i].positions) b.Extend(p);
  return b;
}

// Whether the corners of `b` moved by `t` stay within range: then so does all inside it.
bool CornersWithinRange(const Bounds3f& b, const Transform& t) {
  for (int c = 0; c < 8; ++c) {
    const Vec3f corner(c & 1 ? b.hi.x : b.lo.x, c & 2 ? b.hi.y : b.lo.y, c & 4 ? b.hi.z : b.lo.z);
    if (!WithinCoordinateRange(t.Point(corner))) return false;
  }
  return true;
}

// The exact test, primitive by primitive, where the corners' is inconclusive.
bool PrimitivesWithinRange(const Scene& s, const ObjectSpan& span, const Transform& t,
                           double scale) {
  const float k = static_cast<float>(scale);
  for (uint32_t i = span.sphere_begin; i < span.sphere_end; ++i)
    if (!BallWithinRange(t.Point(s.spheres[i].center), s.spheres[i].radius * k)) return false;
  for (uint32_t i = span.cone_begin; i < span.cone_end; ++i)
    if (!BallWithinRange(t.Point(s.cones[i].base), s.cones[i].base_radius * k) ||
        !BallWithinRange(t.Point(s.cones[i].apex), s.cones[i].apex_radius * k))
      return false;
  for (uint32_t i = span.mesh_begin; i < span.mesh_end; ++i)
    for (const Vec3f& p : s.meshes[i].positions)
      if (!WithinCoordinateRange(t.Point(p))) return false;
  return true;
}

void CheckCamera(const Camera& c, int frame) {
  if (!WithinCoordinateRange(c.eye) || !WithinCoordinateRange(c.look_at))
    throw InputError("frame " + std::to_string(frame) + ": camera 'eye' or 'look_at' lies" +
                     kBeyondRange);
  if (!IsFinite(c.up))
    throw InputError("frame " + std::to_string(frame) + ": camera 'up' is not finite");
  if (!(Length(c.look_at - c.eye) > 0))
    throw InputError("frame " + std::to_string(frame) + ": camera 'look_at' equals 'eye'");
  if (!(Length(Cross(c.look_at - c.eye, c.up)) > 0))
    throw InputError("frame " + std::to_string(frame) +
                     ": camera 'up' is zero or parallel to the view direction");
  if (!(c.fov_degrees > 0 && c.fov_degrees < 180))
    throw InputError("frame " + std::to_string(frame) + ": camera 'fov' is outside (0, 180)");
}

// Indexes a decoded message could hold past the scene's arrays.
void CheckIndexes(const Scene& s, const Animation& a) {
  for (const ObjectSpan& o : a.objects)
    if (o.sphere_begin > o.sphere_end || o.sphere_end > s.spheres.size() ||
        o.cone_begin > o.cone_end || o.cone_end > s.cones.size() || o.mesh_begin > o.mesh_end ||
        o.mesh_end > s.meshes.size())
      throw RuntimeFailure("animation: an object's primitives lie outside the scene");
  for (const Track& t : a.tracks) {
    const size_t limit =
        t.target == TrackTarget::kLightPosition ? s.lights.size() : a.objects.size();
    const bool indexed = t.target >= TrackTarget::kLightPosition;
    if (indexed && (t.index < 0 || static_cast<size_t>(t.index) >= limit))
      throw RuntimeFailure("animation: a track names a light or object the scene lacks");
  }
}

// Each object's transform at `frame`, and in `scales` its uniform scale (radii scale by it).
std::vector<Transform> ObjectPoses(const Animation& animation, int frame,
                                   std::vector<double>* scales) {
  const size_t n = animation.objects.size();
  std::vector<Transform> translate(n), rotate(n);
  scales->assign(n, 1.0);
  for (const Track& track : animation.tracks) {
    if (track.target < TrackTarget::kTranslate) continue;
    const Vec3f v = track.ValueAt(frame);
    if (track.target == TrackTarget::kTranslate) translate[track.index] = Transform::Translate(v);
    if (track.target == TrackTarget::kRotate)
      rotate[track.index] = Transform::Rotate(track.axis, v.x);
    if (track.target == TrackTarget::kScale) (*scales)[track.index] = v.x;
  }
  std::vector<Transform> out(n);
  for (size_t o = 0; o < n; ++o) {
    if (!((*scales)[o] > 0))
      throw InputError("frame " + std::to_string(frame) + ": scale is not positive");
    out[o] = translate[o] * rotate[o] * Transform::Scale(static_cast<float>((*scales)[o]));
  }
  return out;
}

}  // namespace

Vec3f Track::ValueAt(int frame) const {
  if (frame <= keys.front().frame) return keys.front().value;
  if (frame >= keys.back().frame) return keys.back().value;
  size_t i = 0;
  while (keys[i + 1].frame <= frame) ++i;
  const Keyframe& a = keys[i];
  const Keyframe& b = keys[i + 1];
  const double t = static_cast<double>(frame - a.frame) / (b.frame - a.frame);
  double out[3];
  for (int c = 0; c < 3; ++c) {
    const double p1 = Component(a.value, c), p2 = Component(b.value, c);
    if (curve == TrackCurve::kLinear) {
      out[c] = p1 + (p2 - p1) * t;
    } else {
      const double p0 = i > 0 ? Component(keys[i - 1].value, c) : p1;
      const double p3 = i + 2 < keys.size() ? Component(keys[i + 2].value, c) : p2;
      out[c] = CatmullRom(p0, p1, p2, p3, t);
    }
  }
  return Vec3f(static_cast<float>(out[0]), static_cast<float>(out[1]), static_cast<float>(out[2]));
}

Camera CameraAtFrame(const Camera& base, const Animation& animation, int frame) {
  Camera c = base;
  for (const Track& track : animation.tracks) {
    if (track.target == TrackTarget::kEye) c.eye = track.ValueAt(frame);
    if (track.target == TrackTarget::kLookAt) c.look_at = track.ValueAt(frame);
    if (track.target == TrackTarget::kUp) c.up = track.ValueAt(frame);
    if (track.target == TrackTarget::kFov) c.fov_degrees = track.ValueAt(frame).x;
  }
  CheckCamera(c, frame);
  return c;
}

std::vector<Transform> ObjectTransformsAtFrame(const Animation& animation, int frame) {
  std::vector<double> scales;
  return ObjectPoses(animation, frame, &scales);
}

std::vector<int> FirstFramesBeyondRange(const Scene& base, const Animation& animation) {
  const size_t n = animation.objects.size();
  std::vector<int> first(n, 0);
  std::vector<Bounds3f> bounds(n);
  for (size_t o = 0; o < n; ++o) bounds[o] = BoundsOf(base, animation.objects[o]);
  std::vector<double> scales;
  for (int f = 1; f <= animation.frames; ++f) {
    const std::vector<Transform> poses = ObjectPoses(animation, f, &scales);
    for (size_t o = 0; o < n; ++o)
      if (first[o] == 0 && !bounds[o].Empty() && !CornersWithinRange(bounds[o], poses[o]) &&
          !PrimitivesWithinRange(base, animation.objects[o], poses[o], scales[o]))
        first[o] = f;
  }
  return first;
}

bool MovesObjects(const Animation& animation) {
  for (const Track& track : animation.tracks)
    if (track.target >= TrackTarget::kTranslate) return true;
  return false;
}

Scene SceneAtFrame(const Scene& base, const Animation& animation, int frame) {
  Scene s = base;
  if (!animation.animated()) return s;
  CheckIndexes(s, animation);
  s.camera = CameraAtFrame(base.camera, animation, frame);
  for (const Track& track : animation.tracks)
    if (track.target == TrackTarget::kLightPosition)
      s.lights[track.index].position = track.ValueAt(frame);
  std::vector<double> scales;
  const std::vector<Transform> transforms = ObjectPoses(animation, frame, &scales);
  for (size_t o = 0; o < animation.objects.size(); ++o)
    if (!transforms[o].IsIdentity())
      ApplyToObject(animation.objects[o], transforms[o], scales[o], &s);
  return s;
}

std::string EncodeAnimation(const Animation& a) {
  static_assert(std::is_trivially_copyable_v<ObjectSpan> && std::is_trivially_copyable_v<Keyframe>);
  std::string out(kMagic, sizeof kMagic);
  WireWriter w(&out);
  w.Put(static_cast<int32_t>(a.frames));
  w.Put(a.fps);
  w.PutArray(a.objects);
  w.Put(static_cast<uint64_t>(a.tracks.size()));
  for (const Track& t : a.tracks) {
    w.Put(t.target);
    w.Put(t.curve);
    w.Put(t.index);
    w.Put(t.axis);
    w.PutArray(t.keys);
  }
  return out;
}

Animation DecodeAnimation(std::string_view bytes) {
  if (bytes.size() < sizeof kMagic ||
      std::string_view(bytes.data(), sizeof kMagic) != std::string_view(kMagic, sizeof kMagic))
    throw RuntimeFailure("malformed animation message (" + std::to_string(bytes.size()) +
                         " bytes)");
  WireReader r(bytes.substr(sizeof kMagic), "animation");
  Animation a;
  a.frames = r.Get<int32_t>();
  a.fps = r.Get<double>();
  a.objects = r.GetArray<ObjectSpan>();
  const uint64_t tracks = r.Get<uint64_t>();
  if (tracks > bytes.size()) throw RuntimeFailure("malformed animation message: track count");
  for (uint64_t i = 0; i < tracks; ++i) {
    Track t;
    t.target = r.Get<TrackTarget>();
    t.curve = r.Get<TrackCurve>();
    t.index = r.Get<int32_t>();
    t.axis = r.Get<Vec3f>();
    t.keys = r.GetArray<Keyframe>();
    if (t.keys.empty()) throw RuntimeFailure("malformed animation message: a track without keys");
    a.tracks.push_back(std::move(t));
  }
  r.End();
  return a;
}

}  // namespace rowtrace
