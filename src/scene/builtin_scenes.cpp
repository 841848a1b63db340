#include "scene/builtin_scenes.h"

#include <cmath>

#include "core/error.h"
#include "core/numbers.h"

namespace rowtrace {

namespace {

MaterialId Add(Scene& s, const std::string& name, RGB color, float ambient, float diffuse,
               float specular, float shininess, RGB reflection) {
  Material m;
  m.name = name;
  m.pigment.color = color;
  m.ambient = ambient;
  m.diffuse = diffuse;
  m.specular = specular;
  m.shininess = shininess;
  m.reflection = reflection;
  return s.AddMaterial(m);
}

MaterialId AddGlass(Scene& s, const std::string& name, float reflection) {
  Material m;
  m.name = name;
  m.pigment.color = RGB(1);
  m.ambient = 0;
  m.diffuse = 0;
  m.specular = 1;
  m.shininess = 200;
  m.reflection = RGB(reflection);
  m.transmission = RGB(1);
  m.ior = 1.5f;
  m.fresnel = true;
  return s.AddMaterial(m);
}

void AddQuad(TriangleMesh& mesh, Vec3f a, Vec3f b, Vec3f c, Vec3f d) {
  const auto base = static_cast<uint32_t>(mesh.positions.size());
  mesh.positions.insert(mesh.positions.end(), {a, b, c, d});
  mesh.indices.insert(mesh.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
}

// Haines' sphereflake: nine children around each sphere, a third of its radius, touching
// it: six around its equator and three above, all in the hemisphere facing away from the
// parent, so the flake never grows back into itself.
void AddFlake(Scene& s, MaterialId mat, Vec3f center, float radius, Vec3f axis, Vec3f side,
              int depth) {
  s.spheres.push_back(Sphere{center, radius, mat, false});
  if (depth == 0) return;
  const float child_r = radius / 3.0f;
  const float dist = radius + child_r;
  const Vec3f third = Cross(axis, side);
  auto place = [&](float azimuth_deg, float elevation_deg) {
    const float az = Radians(azimuth_deg), el = Radians(elevation_deg);
    const Vec3f dir = Normalize(side * (std::cos(el) * std::cos(az)) +
                                third * (std::cos(el) * std::sin(az)) + axis * std::sin(el));
    // The child's own frame: its axis points outward, its side stays perpendicular to it.
    Vec3f child_side = Cross(axis, dir);
    child_side = Length(child_side) < 1e-6f ? side : Normalize(child_side);
    AddFlake(s, mat, center + dir * dist, child_r, dir, child_side, depth - 1);
  };
  for (int k = 0; k < 6; ++k) place(15.0f + 60.0f * k, 0.0f);
  const float top_elevation = Degrees(std::asin(2.0f / std::sqrt(6.0f)));
  for (int k = 0; k < 3; ++k) place(45.0f + 120.0f * k, top_elevation);
}

}  // namespace

Scene MakeWhittedScene() {
  Scene s;
  s.name = "whitted";
  s.camera = Camera{{0, 3.5f, -7}, {0, 0.8f, 3}, {0, 1, 0}, 45, false, true};
  s.background = RGB(0.30f, 0.50f, 0.80f);
  s.ambient = RGB(1);
  s.lights = {{{-10, 15, -10}, RGB(0.8f)}, {{12, 10, -4}, RGB(0.5f)}};

  Material ground;
  ground.name = "checker";
  ground.pigment.color = RGB(0.9f);
  ground.pigment.checker_other = RGB(0.1f);
  ground.pigment.cell = 1;
  ground.ambient = 0.1f;
  ground.diffuse = 0.8f;
  const MaterialId ground_id = s.AddMaterial(ground);
  TriangleMesh floor;
  floor.name = "ground";
  floor.material = ground_id;
  AddQuad(floor, {-50, 0, -50}, {50, 0, -50}, {50, 0, 50}, {-50, 0, 50});
  s.meshes.push_back(floor);

  const MaterialId mirror = Add(s, "mirror", RGB(0.9f), 0, 0.05f, 1, 200, RGB(0.9f));
  const MaterialId gold =
      Add(s, "gold", RGB(0.95f, 0.80f, 0.50f), 0, 0.05f, 1, 200, RGB(0.90f, 0.75f, 0.45f));
  const MaterialId glass = AddGlass(s, "glass", 0.1f);
  const MaterialId red = Add(s, "red", RGB(0.8f, 0.1f, 0.1f), 0.1f, 0.7f, 0.8f, 60, RGB(0));
  const MaterialId blue = Add(s, "blue", RGB(0.1f, 0.3f, 0.9f), 0.1f, 0.7f, 0.8f, 60, RGB(0));
  s.spheres = {
      {{-2.2f, 1.2f, 3.0f}, 1.2f, mirror, false}, {{2.1f, 1.0f, 4.5f}, 1.0f, gold, false},
      {{0.0f, 1.0f, 1.0f}, 1.0f, glass, false},   {{0.6f, 0.7f, 6.5f}, 0.7f, red, false},
      {{3.2f, 0.6f, 1.5f}, 0.6f, blue, false},
  };
  s.width = 600;
  s.height = 600;
  s.max_depth = 5;
  return s;
}

Scene MakeOrbitScene() {
  Scene s = MakeWhittedScene();
  s.name = "orbit";
  s.width = 640;
  s.height = 360;
  return s;
}

Animation MakeOrbitAnimation() {
  Animation a;
  a.frames = kOrbitFrames;
  a.fps = 24;
  const Scene base = MakeWhittedScene();
  const Vec3f centre(base.camera.look_at.x, base.camera.eye.y, base.camera.look_at.z);
  const Vec3f arm = base.camera.eye - centre;
  // The camera circles once: keys on the circle every 4 frames, Catmull-Rom between them.
  Track eye{TrackTarget::kEye, TrackCurve::kCatmullRom, 0, {0, 1, 0}, {}};
  auto eye_at = [&](int f) {
    const double angle = 2 * M_PI * (f - 1) / kOrbitFrames;
    const double c = std::cos(angle), sn = std::sin(angle);
    const Vec3f turned(static_cast<float>(arm.x * c + arm.z * sn), arm.y,
                       static_cast<float>(arm.z * c - arm.x * sn));
    return Keyframe{f, centre + turned};
  };
  for (int f = 1; f <= kOrbitFrames; f += 4) eye.keys.push_back(eye_at(f));
  eye.keys.push_back(eye_at(kOrbitFrames));
  a.tracks.push_back(eye);
  // The small blue sphere bounces four times: |sin|, keyed every 2 frames, linear.
  constexpr uint32_t kBlue = 4;
  a.objects.push_back(ObjectSpan{kBlue, kBlue + 1, 0, 0, 0, 0});
  Track bounce{TrackTarget::kTranslate, TrackCurve::kLinear, 0, {0, 1, 0}, {}};
  auto height_at = [](int f) {
    const double h = 1.5 * std::abs(std::sin(4 * M_PI * (f - 1) / kOrbitFrames));
    return Keyframe{f, Vec3f(0, static_cast<float>(h), 0)};
  };
  for (int f = 1; f <= kOrbitFrames; f += 2) bounce.keys.push_back(height_at(f));
  bounce.keys.push_back(height_at(kOrbitFrames));
  a.tracks.push_back(bounce);
  // The main light swings across and back.
  const Vec3f light = base.lights[0].position;
  a.tracks.push_back(Track{TrackTarget::kLightPosition,
                           TrackCurve::kLinear,
                           0,
                           {0, 1, 0},
                           {{1, light}, {120, Vec3f(10, 15, -4)}, {kOrbitFrames, light}}});
  return a;
}

Animation BuiltinAnimation(const std::string& spec) {
  if (spec == "orbit") return MakeOrbitAnimation();
  return Animation();
}

Scene MakeSphereflakeScene(int depth) {
  Scene s;
  s.name = "sphereflake";
  // The view, lights and materials of SPD's `balls`, read as an NFF renderer reads them.
  s.camera = Camera{{2.1f, 1.3f, 1.7f}, {0, 0, 0}, {0, 0, 1}, 45, true, false};
  s.background = RGB(0.078f, 0.361f, 0.753f);
  s.ambient = RGB(0);
  const float intensity = 1.0f / std::sqrt(3.0f);
  s.lights = {
      {{4, 3, 2}, RGB(intensity)}, {{1, -4, 4}, RGB(intensity)}, {{-3, 1, 5}, RGB(intensity)}};
  const MaterialId floor_mat = Add(s, "floor", RGB(1, 0.75f, 0.33f), 0, 0.8f, 0, 100000, RGB(0));
  const MaterialId ball = Add(s, "ball", RGB(1, 0.9f, 0.7f), 0, 0.5f, 0.5f, 3.0827f, RGB(0.5f));
  TriangleMesh floor;
  floor.name = "floor";
  floor.material = floor_mat;
  AddQuad(floor, {12, 12, -0.5f}, {-12, 12, -0.5f}, {-12, -12, -0.5f}, {12, -12, -0.5f});
  s.meshes.push_back(floor);
  AddFlake(s, ball, {0, 0, 0}, 0.5f, Normalize(Vec3f(0, 0, 1)), Vec3f(1, 0, 0), depth);
  s.width = 512;
  s.height = 512;
  return s;
}

Scene MakeImbalanceScene() {
  Scene s;
  s.name = "imbalance";
  s.camera = Camera{{0, 0, -10}, {0, 0, 0}, {0, 1, 0}, 40, false, true};
  s.background = RGB(0.2f, 0.2f, 0.25f);
  s.ambient = RGB(1);
  s.lights = {{{-8, 10, -12}, RGB(0.9f)}, {{6, 4, -10}, RGB(0.4f)}};
  const MaterialId glass = AddGlass(s, "glass", 0.05f);
  const MaterialId mirror = Add(s, "mirror", RGB(0.9f), 0, 0.05f, 1, 200, RGB(0.85f));
  const MaterialId tinted =
      Add(s, "gold", RGB(0.9f, 0.7f, 0.3f), 0.05f, 0.1f, 1, 120, RGB(0.8f, 0.6f, 0.3f));
  // A tight 3D pile of glass and mirror balls inside the top-left quarter of the frame,
  // which reflect and refract each other: rays there branch until the depth limit.
  const float r = 0.32f;
  int k = 0;
  for (int layer = 0; layer < 3; ++layer)
    for (int j = 0; j < 5; ++j)
      for (int i = 0; i < 5; ++i, ++k) {
        const Vec3f c(-3.25f + i * 0.66f + (layer % 2) * 0.33f,
                      0.55f + j * 0.66f + (layer % 2) * 0.2f, layer * 0.6f);
        const MaterialId m = (k % 3 == 0) ? glass : (k % 3 == 1 ? mirror : tinted);
        s.spheres.push_back(Sphere{c, r, m, false});
      }
  s.width = 600;
  s.height = 600;
  return s;
}

Scene MakeThinScene() {
  Scene s;
  s.name = "thin";
  s.camera = Camera{{0, 0, -10}, {0, 0, 0}, {0, 1, 0}, 40, false, true};
  s.background = RGB(0.5f, 0.6f, 0.7f);
  s.ambient = RGB(1);
  s.lights = {{{-6, 8, -12}, RGB(0.8f)}};
  // A matte wall behind, lit from one side: a smooth gradient with nothing to interpolate
  // badly, so every error in the image comes from the thin objects.
  Material wall;
  wall.name = "wall";
  wall.pigment.color = RGB(0.8f, 0.78f, 0.7f);
  wall.ambient = 0.15f;
  wall.diffuse = 0.75f;
  const MaterialId wall_id = s.AddMaterial(wall);
  TriangleMesh w;
  w.name = "wall";
  w.material = wall_id;
  AddQuad(w, {-20, -20, 5}, {-20, 20, 5}, {20, 20, 5}, {20, -20, 5});
  s.meshes.push_back(w);

  const MaterialId dark = Add(s, "pole", RGB(0.1f, 0.1f, 0.12f), 0.1f, 0.6f, 0.3f, 20, RGB(0));
  const MaterialId red = Add(s, "wire", RGB(0.8f, 0.1f, 0.05f), 0.1f, 0.7f, 0.3f, 20, RGB(0));
  // At 600 pixels, a 40 degree field and the objects' distance of 10, one pixel spans
  // 2 tan(20 deg) * 10 / 600 = 0.01213 units.
  const float pixel = 2.0f * std::tan(Radians(20.0f)) * 10.0f / 600.0f;
  const float widths[] = {0.3f, 0.5f, 0.75f, 1.0f, 1.5f, 2.0f, 2.5f, 3.0f};
  for (int i = 0; i < 8; ++i) {
    const float x = -3.0f + 0.8f * i + 0.137f;  // off the pixel grid
    const float radius = 0.5f * widths[i] * pixel;
    s.cones.push_back(Cone{{x, -4.0f, 0}, radius, {x, 4.0f, 0}, radius, dark, false});
  }
  const float wire_widths[] = {0.3f, 0.6f, 1.0f, 1.8f, 3.0f};
  for (int i = 0; i < 5; ++i) {
    const float y = -2.5f + 1.1f * i + 0.071f;
    const float radius = 0.5f * wire_widths[i] * pixel;
    // Slightly tilted, so each wire crosses pixel rows and columns at every phase.
    s.cones.push_back(
        Cone{{-4.0f, y, -0.5f}, radius, {4.0f, y + 0.35f, -0.5f}, radius, red, false});
  }
  s.width = 600;
  s.height = 600;
  return s;
}

const std::vector<BuiltinSceneInfo>& BuiltinScenes() {
  static const std::vector<BuiltinSceneInfo> scenes = {
      {"whitted",
       "five spheres (two mirrors, glass, two diffuse) over a checker floor; the default"},
      {"orbit", "whitted animated: the camera circles once in 240 frames, the blue sphere bounces"},
      {"sphereflake", "Haines' sphereflake; sphereflake:D for depth D (default 4: 7,381 spheres)"},
      {"imbalance", "glass and mirror balls piled in one quarter of the frame, nothing elsewhere"},
      {"thin", "poles and wires 0.3 to 3 pixels wide (at 600x600) in front of a smooth wall"},
  };
  return scenes;
}

std::optional<Scene> MakeBuiltinScene(const std::string& spec) {
  const size_t colon = spec.find(':');
  const std::string name = spec.substr(0, colon);
  const std::string param = colon == std::string::npos ? "" : spec.substr(colon + 1);
  auto no_param = [&]() {
    if (colon != std::string::npos) throw UsageError("scene '" + name + "' takes no parameter");
  };
  if (name == "whitted") {
    no_param();
    return MakeWhittedScene();
  }
  if (name == "orbit") {
    no_param();
    return MakeOrbitScene();
  }
  if (name == "imbalance") {
    no_param();
    return MakeImbalanceScene();
  }
  if (name == "thin") {
    no_param();
    return MakeThinScene();
  }
  if (name == "sphereflake") {
    int depth = 4;
    if (colon != std::string::npos) {
      if (!ParseInt(param, &depth) || depth < 0 || depth > 6)
        throw UsageError("sphereflake depth must be an integer from 0 to 6, not '" + param + "'");
    }
    return MakeSphereflakeScene(depth);
  }
  return std::nullopt;
}

}  // namespace rowtrace
