#include <gtest/gtest.h>

#include <map>
#include <string>

#include "core/error.h"
#include "scene/load_scene.h"

namespace rowtrace {
namespace {

Scene Load(const std::string& text, std::map<std::string, std::string> more = {}) {
  more["s.dat"] = text;
  SceneFiles files(std::move(more));
  Scene s = LoadTachyonScene("s.dat", files);
  s.Validate();
  return s;
}

std::string ErrorOf(const std::string& text, std::map<std::string, std::string> more = {}) {
  try {
    Load(text, std::move(more));
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

const std::string kHead = "# a comment before the scene\nBEGIN_SCENE\nRESOLUTION 64 48\n";
const std::string kTexture =
    "TEXTURE AMBIENT 0.1 DIFFUSE 0.8 SPECULAR 0.2 OPACITY 1 PHONG METAL 0.5 PHONG_SIZE 20 "
    "COLOR 1 0.5 0.25 TEXFUNC 0\n";

TEST(TachyonReader, ReadsTheCameraLightsAndEveryObject) {
  const Scene s = Load(kHead + R"(
Camera
  Projection Orthographic
  Zoom 2 Aspectratio 1.5 Antialiasing 3 Raydepth 9
  Center 1 2 3  Viewdir 0 0 2  Updir 0 1 0
End_Camera
light center 0 9 0 rad 0.5 attenuation constant 1 linear 0.1 quadratic 0.01 color 1 1 1
spotlight center 0 9 0 rad 0 direction 0 -1 0 falloff_start 10 falloff_end 20 color 1 0.5 0.5
directional_light direction 0 -2 0 color 0.5 0.5 0.5
background 0.1 0.2 0.3
TEXDEF red AMBIENT 0 DIFFUSE 1 SPECULAR 0 OPACITY 0.5 COLOR 1 0 0 TEXFUNC 0
TEXALIAS rouge red
sphere center 0 0 5 rad 1 red
fcylinder base 0 0 0 apex 0 1 0 rad 0.1 rouge
cylinder center 0 0 0 axis 0 0 3 rad 0.2 red
ring center 0 0 0 normal 0 0 2 inner 0.5 outer 1 red
plane center 0 -1 0 normal 0 1 0 red
box min -1 -1 -1 max 1 1 1 red
tri v0 0 0 0 v1 1 0 0 v2 0 1 0 red
stri v0 0 0 1 v1 1 0 1 v2 0 1 1 n0 0 0 1 n1 0 0 1 n2 0 0 1 red
vcstri v0 0 0 2 v1 1 0 2 v2 0 1 2 n0 0 0 1 n1 0 0 1 n2 0 0 1 c0 1 0 0 c1 0 1 0 c2 0 0 1
  ambient 0 diffuse 1 specular 0 opacity 1 vcst
polycylinder points 3 0 0 0 1 0 0 1 1 0 rad 0.1 red
sphere center 0 0 -5 rad 2 )" +
                       kTexture + "END_SCENE\nthis text after END_SCENE is not read\n");
  EXPECT_EQ(s.shading, ShadingModel::kTachyon);
  EXPECT_EQ(s.width, 64);
  EXPECT_EQ(s.height, 48);
  EXPECT_EQ(s.camera.projection, Projection::kOrthographic);
  EXPECT_EQ(s.camera.zoom, 2);
  EXPECT_EQ(s.camera.aspect, 1.5f);
  EXPECT_EQ(s.samples, 4);  // ANTIALIASING 3: three samples beside the first
  EXPECT_EQ(s.max_depth, 9);
  EXPECT_EQ(s.camera.eye, Vec3f(1, 2, 3));
  EXPECT_EQ(s.camera.look_at, Vec3f(1, 2, 4));
  ASSERT_EQ(s.lights.size(), 3u);
  EXPECT_EQ(s.lights[0].attenuation[2], 0.01f);
  EXPECT_EQ(s.lights[1].kind, LightKind::kSpot);
  EXPECT_NEAR(s.lights[1].spot_outer, 20 * 3.1415926 / 180, 1e-6);
  EXPECT_EQ(s.lights[2].kind, LightKind::kDirectional);
  EXPECT_EQ(s.lights[2].direction, Vec3f(0, -1, 0));
  EXPECT_EQ(s.background, RGB(0.1f, 0.2f, 0.3f));
  // The light of radius 0.5 is a ball of its colour; the textures' spheres, and three
  // polycylinder joints.
  ASSERT_EQ(s.spheres.size(), 6u);
  EXPECT_TRUE(s.materials[s.spheres[0].material].emissive);
  EXPECT_EQ(s.spheres[1].material, s.cones[0].material);  // TEXALIAS names the same texture
  const Material& red = s.materials[s.spheres[1].material];
  EXPECT_EQ(red.transmission, RGB(0.5f));
  EXPECT_EQ(s.cones.size(), 4u);  // FCYLINDER, CYLINDER, two polycylinder segments
  EXPECT_GT(Length(s.cones[1].apex - s.cones[1].base), 1e10f);  // the infinite one
  ASSERT_EQ(s.discs.size(), 2u);
  EXPECT_EQ(s.discs[0].normal, Vec3f(0, 0, 1));
  EXPECT_EQ(s.discs[1].outer, kFarDisc);  // a plane
  EXPECT_EQ(s.boxes.size(), 1u);
  size_t flat = 0, smooth = 0, colored = 0;
  for (const TriangleMesh& m : s.meshes) {
    flat += m.normals.empty();
    smooth += !m.normals.empty() && m.colors.empty();
    colored += !m.colors.empty();
  }
  EXPECT_EQ(flat + smooth + colored, 3u);
  EXPECT_EQ(colored, 1u);
  const Material& inline_texture = s.materials[s.spheres.back().material];
  EXPECT_TRUE(inline_texture.phong_metal);
  EXPECT_EQ(inline_texture.shininess, 20);
  EXPECT_EQ(inline_texture.reflection, RGB(0.2f));
}

TEST(TachyonReader, EqualInlineTexturesShareAMaterial) {
  std::string text = kHead;
  for (int i = 0; i < 100; ++i)
    text += "sphere center " + std::to_string(i) + " 0 10 rad 0.4 " + kTexture;
  const Scene s = Load(text);
  EXPECT_EQ(s.spheres.size(), 100u);
  EXPECT_EQ(s.materials.size(), 1u);
}

TEST(TachyonReader, VertexArraysAndStrips) {
  const Scene s = Load(kHead + R"(
VertexArray Numverts 4
Coords 0 0 0  1 0 0  1 1 0  0 1 0
Normals 0 0 1  0 0 1  0 0 1  0 0 1
Colors 1 0 0  0 1 0  0 0 1  1 1 1
)" + kTexture + R"(
TriMesh 1  0 1 2
TriStrip 4  0 1 3 2
End_VertexArray
)");
  ASSERT_EQ(s.meshes.size(), 1u);
  EXPECT_EQ(s.meshes[0].TriangleCount(), 3u);
  EXPECT_EQ(s.meshes[0].colors.size(), 4u);
  // The strip's second triangle turns, to wind as its first: (3 1 2), not (1 3 2).
  const std::vector<uint32_t> want = {0, 1, 2, 0, 1, 3, 3, 1, 2};
  EXPECT_EQ(s.meshes[0].indices, want);
}

TEST(TachyonReader, ImageMapsAndInlineImages) {
  // A 2x1 binary PPM: red, then blue.
  const std::string ppm =
      std::string("P6\n2 1\n255\n") + std::string("\xff\x00\x00\x00\x00\xff", 6);
  const Scene s = Load(kHead + R"(
ImageDef ::pic Format RGB24 Resolution 2 2 1 Encoding Hex
ff0000 00ff00 00f 123456789abc
sphere center 0 0 5 rad 1 texture ambient 0 diffuse 1 specular 0 opacity 1 color 1 1 1
  texfunc 9 ::pic center 0 0 0 rotate 0 0 0 scale 1 1 1 uaxis 1 0 0 vaxis 0 1 0
sphere center 0 0 9 rad 1 texture ambient 0 diffuse 1 specular 0 opacity 1 color 1 1 1
  texfunc 7 maps/two.ppm center 0 0 0 rotate 0 0 0 scale 1 1 1
)",
                       {{"maps/two.ppm", ppm}});
  ASSERT_EQ(s.textures.size(), 2u);
  const Texture& inline_image = s.textures[0];
  EXPECT_EQ(inline_image.width, 2);
  EXPECT_EQ(inline_image.height, 2);
  const std::vector<uint8_t> texels = {255, 0, 0,   255, 0,    255,  0,    255,
                                       0,   0, 255, 255, 0x12, 0x56, 0x9a, 255};
  EXPECT_EQ(inline_image.rgba, texels);
  EXPECT_EQ(s.textures[1].width, 2);
  EXPECT_EQ(s.materials[s.spheres[1].material].procedural.function,
            TextureFunction::kCylinderImage);
}

TEST(TachyonReader, IncludesReadBesideTheScene) {
  const Scene s = Load(kHead + "INCLUDE parts/ball.dat\nsphere center 0 0 9 rad 1 red\n",
                       {{"parts/ball.dat",
                         "TEXDEF red AMBIENT 0 DIFFUSE 1 SPECULAR 0 OPACITY 1 COLOR 1 0 0 "
                         "TEXFUNC 0\nsphere center 0 0 5 rad 1 red\nEND_SCENE\n"}});
  EXPECT_EQ(s.spheres.size(), 2u);  // the include's END_SCENE ends the include alone
}

// Each bad file: one error at its file, line and column, never a crash or a hang.
// Each group's objects, of every kind, form ranges of object numbers with the group's
// planes; triangles inside a group gather in meshes of their own.
TEST(TachyonReader, ClipGroupsClipTheObjectsBetweenTheirStartAndEnd) {
  const std::string tex =
      "TEXDEF t AMBIENT 0 DIFFUSE 1 SPECULAR 0 OPACITY 1 COLOR 1 1 1 TEXFUNC 0\n";
  const Scene s = Load(kHead + tex + R"(
sphere center 0 0 5 rad 1 t
tri v0 0 0 0 v1 1 0 0 v2 0 1 0 t
start_clipgroup numplanes 2  1 0 0 0.5  0 -1 0 2
sphere center 0 0 6 rad 1 t
tri v0 0 0 1 v1 1 0 1 v2 0 1 1 t
box min -1 -1 -1 max 1 1 1 t
start_clipgroup numplanes 1  0 0 1 3
sphere center 0 0 7 rad 1 t
end_clipgroup
sphere center 0 0 8 rad 1 t
tri v0 0 0 2 v1 1 0 2 v2 0 1 2 t
END_SCENE
)");
  ASSERT_EQ(s.spheres.size(), 4u);
  ASSERT_EQ(s.meshes.size(), 3u);  // before, inside, after the group
  ASSERT_EQ(s.clip_planes.size(), 3u);
  EXPECT_EQ(s.clip_planes[0].normal, Vec3f(1, 0, 0));
  EXPECT_EQ(s.clip_planes[0].offset, 0.5f);
  EXPECT_EQ(s.clip_planes[1].normal, Vec3f(0, -1, 0));
  EXPECT_EQ(s.clip_planes[2].offset, 3.0f);
  auto planes_of = [&](uint32_t object) -> std::pair<uint32_t, uint32_t> {
    const ClipRange* r = s.ClipOf(object);
    return r ? std::pair{r->first_plane, r->plane_count} : std::pair{0u, 0u};
  };
  EXPECT_EQ(planes_of(0), std::pair(0u, 0u));  // before the groups
  EXPECT_EQ(planes_of(1), std::pair(0u, 2u));
  EXPECT_EQ(planes_of(2), std::pair(2u, 1u));  // the second group replaced the first
  EXPECT_EQ(planes_of(3), std::pair(0u, 0u));  // after END_CLIPGROUP
  EXPECT_EQ(planes_of(s.FirstMeshObject()), std::pair(0u, 0u));
  EXPECT_EQ(planes_of(s.FirstMeshObject() + 1), std::pair(0u, 2u));
  EXPECT_EQ(planes_of(s.FirstMeshObject() + 2), std::pair(0u, 0u));
  EXPECT_EQ(planes_of(s.FirstBoxObject()), std::pair(0u, 2u));
  EXPECT_TRUE(s.ClippedAway(*s.ClipOf(1), Vec3f(0.6f, 0, 0)));
  EXPECT_TRUE(s.ClippedAway(*s.ClipOf(1), Vec3f(0, -2.5f, 0)));
  EXPECT_FALSE(s.ClippedAway(*s.ClipOf(1), Vec3f(0.5f, -2, 0)));
  EXPECT_EQ(ErrorOf(kHead + "start_clipgroup planes 1\n"),
            "s.dat:4:17: the clip group: expected NUMPLANES, found 'planes'");
  EXPECT_EQ(ErrorOf(kHead + "start_clipgroup numplanes 2 1 0 0 1 0 1\n"),
            "s.dat:5:1: the file ends where a clip plane should be");
}

TEST(TachyonReader, HostileInputIsAnErrorAtItsLine) {
  EXPECT_EQ(ErrorOf("RESOLUTION 10 10\n"),
            "s.dat:1:1: a Tachyon scene begins with BEGIN_SCENE, not 'RESOLUTION' (only # "
            "comments may come before it)");
  EXPECT_EQ(ErrorOf(kHead + "sphere center 0 0"),
            "s.dat:4:18: the file ends where the sphere's center should be");
  EXPECT_EQ(ErrorOf(kHead + "spere center 0 0 5 rad 1 red\n"),
            "s.dat:4:1: expected an object, light or setting, found 'spere'; did you mean "
            "'SPHERE'?");
  EXPECT_EQ(ErrorOf(kHead + "sphere center 0 0 5 rad 1 red\n"),
            "s.dat:4:27: no texture named 'red' is defined before it (TEXDEF), nor is it a "
            "TEXTURE block");
  EXPECT_EQ(ErrorOf(kHead + "sphere center 0 0 x rad 1 red\n"),
            "s.dat:4:19: the sphere's center: expected a number, found 'x'");
  EXPECT_EQ(ErrorOf(kHead + "VertexArray Numverts 99999999999\n"),
            "s.dat:4:22: the vertex count: expected a whole number, found '99999999999'");
  EXPECT_EQ(ErrorOf(kHead + "VertexArray Numverts 3 Coords 0 0 0 1 0 0 0 1 0 Normals 0 0 1 0 0 "
                            "1 0 0 1 TriMesh 1 0 1 3 End_VertexArray\n"),
            "s.dat:4:89: a triangle's vertex 3 is not a vertex of the array (0 to 2)");
  EXPECT_EQ(ErrorOf(kHead + "INCLUDE a.dat\n", {{"a.dat", "INCLUDE s.dat\n"}}),
            "a.dat:1:9: INCLUDE 's.dat' includes a file that is including it");
  EXPECT_EQ(ErrorOf(kHead + "sphere center 0 0 5 rad 1 texture ambient 0 diffuse 1 specular 0 "
                            "opacity 1 color 1 1 1 texfunc 7 none.ppm center 0 0 0 rotate 0 0 0 "
                            "scale 1 1 1\n"),
            "s.dat:4:98: image 'none.ppm' is not there (none.ppm)");
  EXPECT_EQ(ErrorOf(kHead + "sphere center 0 0 1e13 rad 1 red\n"),
            "s.dat:4:15: the sphere's center lies beyond +-1e12 (the range of coordinates "
            "rowtrace renders)");
  EXPECT_EQ(ErrorOf(kHead + "scalarvol min 0 0 0 max 1 1 1 dim 2 2 2 file v.raw red\n"),
            "s.dat:4:1: SCALARVOL: volume rendering is not supported");
}

// A big file's spheres and cylinders are read ahead in chunks; the scene, and any error,
// must be the reading's without them: here with chunks of a few statements, so that
// statements cross the cuts, a texture named Sphere stands at a line's start, TEXDEFs,
// comments, a clip group, triangles and inline textures come between, and a name is used
// before it is defined (an error the reading proper must report at its line).
std::string BigScene(int n, bool undefined_name) {
  std::string text =
      kHead + "TEXDEF Sphere AMBIENT 0 DIFFUSE 0.5 SPECULAR 0 OPACITY 1 COLOR 0 1 0 TEXFUNC 0\n";
  for (int i = 0; i < n; ++i) {
    const std::string x = std::to_string(i % 97) + "." + std::to_string(i % 7);
    switch (i % 9) {
      case 0:
        text += "SPHERE CENTER " + x + " 1 2 RAD 0.5 Sphere\n";
        break;
      case 1:
        text += "Sphere\n  Center 1 " + x +
                " 2\n  Rad 0.25\nTexture\n  Ambient 0 Diffuse 0.65 "
                "Specular 0 Opacity 1\n  Phong Plastic 0.5 Phong_size 40 Color 0." +
                std::to_string(i % 5) + " 0.5 0.5 TexFunc 0\n";
        break;
      case 2:
        text += "FCYLINDER BASE 0 0 " + x + " APEX 1 1 " + x + " RAD 0.1\n  Sphere\n";
        break;
      case 3:
        text += "# FCYLINDER in a comment\nfcylinder base 1 1 1 apex 1 1 1 rad 0.1 Sphere\n";
        break;
      case 4:
        text += "TEXDEF t" + std::to_string(i) +
                " AMBIENT 0 DIFFUSE 0.5 SPECULAR 0 OPACITY 1 COLOR 1 0 " + x +
                " TEXFUNC 3 CENTER 0 0 0 ROTATE 0 0 0 SCALE 1 1 1\nSPHERE CENTER 0 0 " + x +
                " RAD 1 t" + std::to_string(i) + "\n";
        break;
      case 5:
        text += i % 2 ? "START_CLIPGROUP NUMPLANES 1 1 0 0 " + x + "\n" : "END_CLIPGROUP\n";
        break;
      case 6:
        text += "TRI V0 0 0 " + x + " V1 1 0 0 V2 0 1 0 Sphere\n";
        break;
      default:
        text += "SPHERE CENTER " + x + " " + x + " 0 RAD 0.75 " + kTexture;
    }
  }
  if (undefined_name) text += "SPHERE CENTER 0 0 0 RAD 1 later\nTEXDEF later " + kTexture;
  for (int i = 0; i < n / 4; ++i)
    text += "SPHERE CENTER 3 3 " + std::to_string(i) + " RAD 1 Sphere\n";
  return text;
}

TEST(TachyonReader, ChunksReadAheadGiveTheSceneOfTheWholeReading) {
  const std::string text = BigScene(600, false);
  auto load = [&](size_t chunk) {
    SceneFiles files({{"s.dat", text}});
    return LoadTachyonScene("s.dat", files, chunk);
  };
  const Scene whole = load(size_t{1} << 40);  // never read ahead
  ASSERT_GT(whole.spheres.size(), 300u);
  for (size_t chunk : {size_t{40}, size_t{333}, size_t{4000}}) {
    SCOPED_TRACE(chunk);
    const Scene s = load(chunk);
    ASSERT_EQ(s.spheres.size(), whole.spheres.size());
    for (size_t i = 0; i < s.spheres.size(); ++i) {
      EXPECT_EQ(s.spheres[i].center, whole.spheres[i].center) << i;
      EXPECT_EQ(s.spheres[i].radius, whole.spheres[i].radius) << i;
      EXPECT_EQ(s.spheres[i].material, whole.spheres[i].material) << i;
    }
    ASSERT_EQ(s.cones.size(), whole.cones.size());
    for (size_t i = 0; i < s.cones.size(); ++i) {
      EXPECT_EQ(s.cones[i].base, whole.cones[i].base) << i;
      EXPECT_EQ(s.cones[i].apex, whole.cones[i].apex) << i;
      EXPECT_EQ(s.cones[i].material, whole.cones[i].material) << i;
    }
    ASSERT_EQ(s.materials.size(), whole.materials.size());
    for (size_t i = 0; i < s.materials.size(); ++i)
      EXPECT_EQ(s.materials[i].pigment.color, whole.materials[i].pigment.color) << i;
    ASSERT_EQ(s.meshes.size(), whole.meshes.size());
    ASSERT_EQ(s.clip_ranges.size(), whole.clip_ranges.size());
    for (size_t i = 0; i < s.clip_ranges.size(); ++i) {
      EXPECT_EQ(s.clip_ranges[i].first_object, whole.clip_ranges[i].first_object);
      EXPECT_EQ(s.clip_ranges[i].end_object, whole.clip_ranges[i].end_object);
    }
  }
  // The error of a name used before its TEXDEF, at its line, chunks or not.
  const std::string bad = BigScene(600, true);
  std::string errors[2];
  for (int k = 0; k < 2; ++k) {
    SceneFiles files({{"s.dat", bad}});
    try {
      LoadTachyonScene("s.dat", files, k ? 50 : size_t{1} << 40);
    } catch (const InputError& e) {
      errors[k] = e.what();
    }
  }
  EXPECT_NE(errors[0].find("no texture named 'later'"), std::string::npos) << errors[0];
  EXPECT_EQ(errors[1], errors[0]);
}

}  // namespace
}  // namespace rowtrace
