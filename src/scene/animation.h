// Keyframed change over a sequence of frames: the camera, lights' positions and objects'
// transforms follow tracks of keys. Frames are numbered from 1. A frame's scene is a pure
// function of the base scene, the animation and the frame number, so a frame rendered
// alone is the same frame as inside any sequence.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/transform.h"
#include "scene/scene.h"

namespace rowtrace {

enum class TrackCurve : uint8_t { kLinear, kCatmullRom };

enum class TrackTarget : uint8_t {
  kEye,
  kLookAt,
  kUp,
  kFov,
  kLightPosition,
  kTranslate,  // of an animated object
  kRotate,     // degrees about Track::axis, through the origin
  kScale,      // uniform
};

struct Keyframe {
  int32_t frame = 1;
  Vec3f value;  // a number (fov, degrees, scale) in x
};

struct Track {
  TrackTarget target = TrackTarget::kEye;
  TrackCurve curve = TrackCurve::kLinear;
  int32_t index = 0;  // the light, or the animated object (Animation::objects)
  Vec3f axis{0, 1, 0};
  std::vector<Keyframe> keys;  // frames strictly increasing, at least one

  // Held at the first key before it and at the last after it.
  Vec3f ValueAt(int frame) const;
};

// The primitives one animated object of the file became: [begin, end) of each array.
struct ObjectSpan {
  uint32_t sphere_begin = 0, sphere_end = 0;
  uint32_t cone_begin = 0, cone_end = 0;
  uint32_t mesh_begin = 0, mesh_end = 0;
};

struct Animation {
  int frames = 0;  // 0: a still scene
  double fps = 24;
  std::vector<ObjectSpan> objects;
  std::vector<Track> tracks;

  bool animated() const { return frames > 0; }
};

struct AnimatedScene {
  Scene base;  // frame 1's values where a track sets them
  Animation animation;
};

// The camera at `frame`; throws InputError ("frame N: ...") when it is degenerate.
Camera CameraAtFrame(const Camera& base, const Animation& animation, int frame);

// Each animated object's transform at `frame`: scale, then rotation, then translation, as
// SceneAtFrame applies them. Throws InputError for a scale that is not positive.
std::vector<Transform> ObjectTransformsAtFrame(const Animation& animation, int frame);

// For each animated object, the first frame at which it reaches beyond kMaxCoordinate, or 0
// if it never does. `base` is the scene the objects' spans index.
std::vector<int> FirstFramesBeyondRange(const Scene& base, const Animation& animation);

// Whether any track moves an object (rather than only the camera or lights).
bool MovesObjects(const Animation& animation);

// The scene at `frame` (1..frames; the base itself for a still scene). Objects' tracks
// apply scale, then rotation, then translation to their coordinates as loaded. Throws
// InputError when the frame's camera is degenerate.
Scene SceneAtFrame(const Scene& base, const Animation& animation, int frame);

// The animation as bytes for the other ranks, and back; DecodeAnimation throws
// RuntimeFailure on malformed bytes.
std::string EncodeAnimation(const Animation& animation);
Animation DecodeAnimation(std::string_view bytes);

}  // namespace rowtrace
