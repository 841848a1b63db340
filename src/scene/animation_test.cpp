#include "scene/animation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>

#include "core/error.h"
#include "scene/builtin_scenes.h"
#include "scene/json_loader.h"
#include "scene/load_scene.h"

namespace rowtrace {
namespace {

const char* kPath = "dir/anim.json";

AnimatedScene LoadAnimated(const std::string& text) {
  SceneFiles files(std::map<std::string, std::string>{{kPath, text}});
  AnimatedScene out;
  out.base = LoadJsonScene(kPath, files, nullptr, &out.animation);
  return out;
}

std::string ErrorOf(const std::string& text) {
  try {
    LoadAnimated(text);
  } catch (const InputError& e) {
    EXPECT_EQ(e.exit_code(), 2);
    return e.what();
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return "";
}

// A scene of `frames` frames whose camera, first light and one sphere are animated.
std::string Scene(const std::string& frames, const std::string& sphere_animate) {
  return R"({"frames": )" + frames + R"(, "fps": 30,
  "camera": {"eye": {"interpolation": "linear",
                     "keys": [{"frame": 1, "value": [0, 0, -10]}, {"frame": 11, "value": [10, 0, -10]}]},
             "look_at": [0, 0, 0],
             "fov": {"keys": [{"frame": 1, "value": 40}, {"frame": 5, "value": 60}]}},
  "lights": [{"position": {"interpolation": "catmull-rom",
                           "keys": [{"frame": 1, "value": [0, 10, 0]}, {"frame": 3, "value": [2, 10, 0]},
                                    {"frame": 5, "value": [4, 10, 0]}]}}],
  "materials": [{"name": "m"}],
  "objects": [{"type": "sphere", "center": [1, 0, 0], "radius": 1, "material": "m"},
              {"type": "sphere", "center": [1, 0, 0], "radius": 1, "material": "m",
               "animate": )" +
         sphere_animate + "}]}";
}

const std::string kMove = R"({"translate": {"keys": [{"frame": 1, "value": [0, 0, 0]},
                                                      {"frame": 11, "value": [0, 5, 0]}]},
                               "rotate": {"axis": [0, 0, 1], "keys": [{"frame": 11, "value": 90}]},
                               "scale": {"keys": [{"frame": 1, "value": 2}]}})";

TEST(Track, LinearAndCatmullRomPassThroughTheirKeysAndHoldOutside) {
  Track t;
  t.keys = {{2, Vec3f(0, 0, 0)}, {4, Vec3f(2, 4, 8)}, {8, Vec3f(6, 4, 0)}};
  EXPECT_EQ(t.ValueAt(1).x, 0);  // before the first key
  EXPECT_FLOAT_EQ(t.ValueAt(3).y, 2);
  EXPECT_FLOAT_EQ(t.ValueAt(6).x, 4);
  EXPECT_EQ(t.ValueAt(9).x, 6);  // after the last
  t.curve = TrackCurve::kCatmullRom;
  for (const Keyframe& k : t.keys) EXPECT_EQ(t.ValueAt(k.frame).z, k.value.z);
  // Catmull-Rom bends where linear does not: (0, 0, 8, 0) at t = 1/2 is
  // (2*0 + 8*0.5 + (0 - 0 + 32 - 0)*0.25 + (0 - 0 - 24 + 0)*0.125) / 2 = 4.5.
  EXPECT_FLOAT_EQ(t.ValueAt(3).z, 4.5f);
}

TEST(Animation, JsonTracksDriveCameraLightAndObject) {
  const AnimatedScene a = LoadAnimated(Scene("11", kMove));
  ASSERT_TRUE(a.animation.animated());
  EXPECT_EQ(a.animation.frames, 11);
  EXPECT_EQ(a.animation.fps, 30);
  EXPECT_EQ(a.base.camera.eye.x, 0);  // the base is frame 1
  const rowtrace::Scene f6 = SceneAtFrame(a.base, a.animation, 6);
  EXPECT_FLOAT_EQ(f6.camera.eye.x, 5);
  EXPECT_FLOAT_EQ(f6.camera.fov_degrees, 60);
  EXPECT_FLOAT_EQ(f6.lights[0].position.x, 4);
  const rowtrace::Scene f11 = SceneAtFrame(a.base, a.animation, 11);
  // Scaled by 2, turned 90 degrees about z, lifted by 5: (1, 0, 0) -> (0, 2, 0) -> (0, 7, 0).
  EXPECT_NEAR(f11.spheres[1].center.x, 0, 1e-5);
  EXPECT_NEAR(f11.spheres[1].center.y, 7, 1e-5);
  EXPECT_FLOAT_EQ(f11.spheres[1].radius, 2);
  EXPECT_EQ(f11.spheres[0].center.x, 1);  // not animated
}

TEST(Animation, AFrameIsTheSameWhicheverFramesCameBefore) {
  const AnimatedScene a = LoadAnimated(Scene("11", kMove));
  const rowtrace::Scene alone = SceneAtFrame(a.base, a.animation, 7);
  for (int f = 1; f <= 11; ++f) SceneAtFrame(a.base, a.animation, f);
  const rowtrace::Scene again = SceneAtFrame(a.base, a.animation, 7);
  EXPECT_EQ(alone.camera.eye.x, again.camera.eye.x);
  EXPECT_EQ(alone.camera.fov_degrees, again.camera.fov_degrees);
  EXPECT_EQ(alone.lights[0].position.x, again.lights[0].position.x);
  EXPECT_EQ(alone.spheres[1].center.y, again.spheres[1].center.y);
}

TEST(Animation, ErrorsNameTheirLineAndColumn) {
  const std::string out_of_order = R"({"frames": 10, "camera": {"eye": {"keys": [
  {"frame": 5, "value": [0, 0, 0]},
  {"frame": 3, "value": [1, 0, 0]}]}, "look_at": [0, 0, 1]}})";
  EXPECT_EQ(ErrorOf(out_of_order),
            "dir/anim.json:3:13: keyframes out of order: frame 3 after frame 5 (frames must "
            "increase)");
  EXPECT_EQ(ErrorOf(Scene("4", kMove)).substr(0, 16), "dir/anim.json:3:");
  EXPECT_NE(ErrorOf(Scene("4", kMove)).find("frame must be from 1 to 4, not 11"),
            std::string::npos);
  const std::string unknown = ErrorOf(Scene("11", R"({"translat": {"keys": []}})"));
  EXPECT_NE(unknown.find("unknown track 'translat'"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("did you mean 'translate'"), std::string::npos) << unknown;
  EXPECT_NE(ErrorOf(R"({"camera": {"eye": {"keys": [{"frame": 1, "value": [0, 0, 0]}]},
                        "look_at": [0, 0, 1]}})")
                .find("a track needs the scene's 'frames'"),
            std::string::npos);
  // The camera meets its target at frame 3: refused at load, not mid-sequence.
  EXPECT_NE(ErrorOf(R"({"frames": 5, "camera": {"eye": {"keys": [{"frame": 1, "value": [0, 0, 0]},
    {"frame": 5, "value": [0, 0, 2]}]}, "look_at": [0, 0, 1]}})")
                .find("frame 3: camera 'look_at' equals 'eye'"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Scene("11", R"({"rotate": {"keys": [{"frame": 1, "value": 3}]}})"))
                .find("missing required key 'axis'"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Scene("11", R"({"scale": {"interpolation": "catmull-rom", "keys": [
    {"frame": 1, "value": 3}, {"frame": 3, "value": 3}, {"frame": 5, "value": 0.01},
    {"frame": 7, "value": 0.01}]}})"))
                .find("not positive at frame 6"),
            std::string::npos);
}

// A track that carries an object, a light or the camera out of the range of coordinates
// rowtrace renders is refused at load, at the track, with the first such frame; before,
// such frames rendered wrong with exit 0.
TEST(Animation, FramesBeyondTheCoordinateRangeAreRefused) {
  // Linear from 1 to 1.1e12 over 11 frames: the sphere (centre x 1, radius 1) spans
  // 2 scale, 8.8e11 at frame 5 and 1.1e12 at frame 6.
  EXPECT_EQ(ErrorOf(Scene("11", R"({"scale": {"keys": [{"frame": 1, "value": 1},
                                                       {"frame": 11, "value": 1.1e12}]}})")),
            "dir/anim.json:12:27: frame 6: the object moves beyond +-1e12 (the range of "
            "coordinates rowtrace renders)");
  // A key's value itself, far beyond a float's range.
  EXPECT_NE(ErrorOf(Scene("11", R"({"translate": {"keys": [{"frame": 1, "value": [0, 0, 0]},
                                        {"frame": 2, "value": [0, 3e38, 0]}]}})"))
                .find("frame 2: the object moves beyond +-1e12"),
            std::string::npos);
  // Keys within range whose Catmull-Rom curve overshoots it: 1.05e12 at frame 4.
  EXPECT_NE(ErrorOf(Scene("11", R"({"translate": {"interpolation": "catmull-rom", "keys": [
    {"frame": 1, "value": [0, 0, 0]}, {"frame": 3, "value": [9.9e11, 0, 0]},
    {"frame": 5, "value": [9.9e11, 0, 0]}]}})"))
                .find("frame 4: the object moves beyond"),
            std::string::npos);
  // Turned by 45 degrees at frame 6, the corners of the sphere's box reach 1.04e12 but the
  // sphere itself only 8.4e11: the exact test lets it through.
  EXPECT_NO_THROW(LoadAnimated(Scene("11", R"({"scale": {"keys": [{"frame": 1, "value": 4.9e11}]},
    "rotate": {"axis": [0, 0, 1], "keys": [{"frame": 1, "value": 0}, {"frame": 11, "value": 90}]}})")));
  EXPECT_NE(ErrorOf(R"({"frames": 5, "camera": {"eye": {"keys": [{"frame": 1, "value": [0, 0, -5]},
    {"frame": 5, "value": [0, 0, -5e12]}]}, "look_at": [0, 0, 1]}})")
                .find("frame 2: camera 'eye' or 'look_at' lies beyond +-1e12"),
            std::string::npos);
  EXPECT_EQ(ErrorOf(R"({"frames": 5, "camera": {"eye": [0, 0, -5], "look_at": [0, 0, 1]},
    "lights": [{"position": {"keys": [{"frame": 1, "value": [0, 0, 0]},
                                      {"frame": 5, "value": [0, 0, 4.4e12]}]}}]})"),
            "dir/anim.json:2:29: frame 2: light 'position' lies beyond +-1e12 (the range of "
            "coordinates rowtrace renders)");
}

TEST(Animation, BytesRoundTripAndMalformedBytesAreRefused) {
  const AnimatedScene a = LoadAnimated(Scene("11", kMove));
  const Animation back = DecodeAnimation(EncodeAnimation(a.animation));
  EXPECT_EQ(EncodeAnimation(back), EncodeAnimation(a.animation));
  ASSERT_EQ(back.tracks.size(), a.animation.tracks.size());
  const rowtrace::Scene x = SceneAtFrame(a.base, back, 9);
  const rowtrace::Scene y = SceneAtFrame(a.base, a.animation, 9);
  EXPECT_EQ(x.spheres[1].center.y, y.spheres[1].center.y);
  std::string bytes = EncodeAnimation(a.animation);
  EXPECT_THROW(DecodeAnimation(bytes.substr(0, bytes.size() - 1)), RuntimeFailure);
  EXPECT_THROW(DecodeAnimation("RTSCENE1"), RuntimeFailure);
  Animation bad = a.animation;
  bad.tracks.back().index = 7;  // an object the scene lacks
  EXPECT_THROW(SceneAtFrame(a.base, DecodeAnimation(EncodeAnimation(bad)), 2), RuntimeFailure);
}

TEST(Orbit, CameraCirclesOnceBlueSphereBouncesLightMoves) {
  SceneFiles none;
  const AnimatedScene orbit = LoadAnimatedScene("orbit", none);
  ASSERT_EQ(orbit.animation.frames, kOrbitFrames);
  const rowtrace::Scene whitted = MakeWhittedScene();
  const Vec3f centre(whitted.camera.look_at.x, whitted.camera.eye.y, whitted.camera.look_at.z);
  const float radius = Length(whitted.camera.eye - centre);
  float highest = 0, lowest = 1e9f, widest = 0;
  for (int f = 1; f <= kOrbitFrames; ++f) {
    const rowtrace::Scene s = SceneAtFrame(orbit.base, orbit.animation, f);
    EXPECT_NEAR(Length(s.camera.eye - centre), radius, 2e-3f * radius) << f;
    const Sphere& blue = s.spheres[4];
    lowest = std::min(lowest, blue.center.y - blue.radius);
    highest = std::max(highest, blue.center.y - blue.radius);
    widest = std::max(widest, Length(s.lights[0].position - whitted.lights[0].position));
  }
  EXPECT_GE(lowest, -1e-5f);  // never sinks into the floor
  EXPECT_GT(highest, 1.4f);
  EXPECT_GT(widest, 10.0f);
  // A quarter of the way round, the camera looks from the side.
  const rowtrace::Scene quarter = SceneAtFrame(orbit.base, orbit.animation, 61);
  EXPECT_NEAR(std::abs(quarter.camera.eye.x - centre.x), radius, 1e-3f * radius);
  EXPECT_EQ(orbit.base.width, 640);
}

}  // namespace
}  // namespace rowtrace
