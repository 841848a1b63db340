#include "scene/json_loader.h"

#include <gtest/gtest.h>
#include <stb_image_write.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include "accel/accel.h"
#include "accel/parallel.h"
#include "cluster/frame.h"
#include "core/error.h"
#include "interp/interpolator.h"
#include "render/renderer.h"
#include "scene/builtin_scenes.h"
#include "scene/load_scene.h"

namespace rowtrace {
namespace {

namespace fs = std::filesystem;

const std::string kRepo = ROWTRACE_SOURCE_DIR;

// Scenes are served from memory under this path; includes resolve next to it.
const char* kPath = "dir/scene.json";

Scene Load(const std::string& text, std::map<std::string, std::string> more = {},
           std::set<std::string>* keys = nullptr) {
  more[kPath] = text;
  SceneFiles files(std::move(more));
  Scene s = LoadJsonScene(kPath, files, keys);
  s.Validate();
  return s;
}

// The whole message of the InputError that loading `text` throws.
std::string ErrorOf(const std::string& text, std::map<std::string, std::string> more = {}) {
  try {
    Load(text, std::move(more));
  } catch (const InputError& e) {
    EXPECT_EQ(e.exit_code(), 2);
    return e.what();
  }
  ADD_FAILURE() << "no error for:\n" << text.substr(0, 300);
  return "";
}

// A camera that needs no attention, to keep the error tests short.
const std::string kCam = R"("camera": {"eye": [0, 0, 0], "look_at": [0, 0, 1]})";

// `{kCam, <body>}` with one material "m" and the objects given.
std::string WithObjects(const std::string& objects) {
  return "{" + kCam + R"(, "materials": [{"name": "m"}], "objects": [)" + objects + "]}";
}

Image Render(const Scene& scene, int w, int h) {
  const Accel accel(scene);
  RenderSettings rs;
  rs.width = w;
  rs.height = h;
  rs.samples_per_pixel = 1;
  rs.max_depth = scene.max_depth;
  FloatModeGuard float_mode;
  const Renderer renderer(scene, accel, rs);
  const Interpolator bands(renderer, InterpSettings{});
  RunOptions run;
  run.progress = false;
  return RenderFrameLocal(bands, run, 2).pixels.linear;
}

void ExpectSameMaterial(const Material& a, const Material& b) {
  SCOPED_TRACE(a.name);
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.pigment.color, b.pigment.color);
  EXPECT_EQ(a.pigment.checker_other, b.pigment.checker_other);
  EXPECT_EQ(a.pigment.cell, b.pigment.cell);
  EXPECT_EQ(a.ambient, b.ambient);
  EXPECT_EQ(a.diffuse, b.diffuse);
  EXPECT_EQ(a.specular, b.specular);
  EXPECT_EQ(a.shininess, b.shininess);
  EXPECT_EQ(a.reflection, b.reflection);
  EXPECT_EQ(a.transmission, b.transmission);
  EXPECT_EQ(a.ior, b.ior);
  EXPECT_EQ(a.fresnel, b.fresnel);
}

// Field by field and bit for bit: floats compared with ==.
void ExpectSameScene(const Scene& a, const Scene& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.camera.eye, b.camera.eye);
  EXPECT_EQ(a.camera.look_at, b.camera.look_at);
  EXPECT_EQ(a.camera.up, b.camera.up);
  EXPECT_EQ(a.camera.fov_degrees, b.camera.fov_degrees);
  EXPECT_EQ(a.camera.fov_between_pixel_centres, b.camera.fov_between_pixel_centres);
  EXPECT_EQ(a.camera.left_handed, b.camera.left_handed);
  EXPECT_EQ(a.background, b.background);
  EXPECT_EQ(a.ambient, b.ambient);
  ASSERT_EQ(a.lights.size(), b.lights.size());
  for (size_t i = 0; i < a.lights.size(); ++i) {
    EXPECT_EQ(a.lights[i].position, b.lights[i].position);
    EXPECT_EQ(a.lights[i].color, b.lights[i].color);
  }
  ASSERT_EQ(a.materials.size(), b.materials.size());
  for (size_t i = 0; i < a.materials.size(); ++i)
    ExpectSameMaterial(a.materials[i], b.materials[i]);
  ASSERT_EQ(a.spheres.size(), b.spheres.size());
  for (size_t i = 0; i < a.spheres.size(); ++i) {
    EXPECT_EQ(a.spheres[i].center, b.spheres[i].center);
    EXPECT_EQ(a.spheres[i].radius, b.spheres[i].radius);
    EXPECT_EQ(a.spheres[i].material, b.spheres[i].material);
    EXPECT_EQ(a.spheres[i].inside_only, b.spheres[i].inside_only);
  }
  ASSERT_EQ(a.cones.size(), b.cones.size());
  for (size_t i = 0; i < a.cones.size(); ++i) {
    EXPECT_EQ(a.cones[i].base, b.cones[i].base);
    EXPECT_EQ(a.cones[i].apex, b.cones[i].apex);
    EXPECT_EQ(a.cones[i].base_radius, b.cones[i].base_radius);
    EXPECT_EQ(a.cones[i].apex_radius, b.cones[i].apex_radius);
    EXPECT_EQ(a.cones[i].material, b.cones[i].material);
    EXPECT_EQ(a.cones[i].inside_only, b.cones[i].inside_only);
  }
  ASSERT_EQ(a.meshes.size(), b.meshes.size());
  for (size_t i = 0; i < a.meshes.size(); ++i) {
    EXPECT_EQ(a.meshes[i].name, b.meshes[i].name);
    EXPECT_EQ(a.meshes[i].positions, b.meshes[i].positions);
    EXPECT_EQ(a.meshes[i].normals, b.meshes[i].normals);
    EXPECT_EQ(a.meshes[i].indices, b.meshes[i].indices);
    EXPECT_EQ(a.meshes[i].material, b.meshes[i].material);
    EXPECT_EQ(a.meshes[i].face_materials, b.meshes[i].face_materials);
  }
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.max_depth, b.max_depth);
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// ---- the built-in scene as a file ----

TEST(JsonWhitted, FileDescribesTheBuiltinExactly) {
  SceneFiles files;
  const Scene from_file = LoadScene(kRepo + "/scenes/whitted.json", files);
  ExpectSameScene(from_file, MakeWhittedScene());
}

TEST(JsonWhitted, RendersByteIdenticalToTheBuiltin) {
  SceneFiles files;
  const Scene from_file = LoadScene(kRepo + "/scenes/whitted.json", files);
  const Scene builtin = MakeWhittedScene();
  const Image a = Render(from_file, 96, 64);
  const Image b = Render(builtin, 96, 64);
  ASSERT_EQ(a.pixels().size(), b.pixels().size());
  EXPECT_EQ(std::memcmp(a.pixels().data(), b.pixels().data(), a.pixels().size() * sizeof(RGB)), 0);
}

// Every .json under scenes/ loads and validates.
TEST(JsonExamples, AllSceneFilesLoad) {
  int count = 0;
  for (const auto& entry : fs::recursive_directory_iterator(kRepo + "/scenes")) {
    if (entry.path().extension() != ".json") continue;
    SCOPED_TRACE(entry.path().string());
    SceneFiles files;
    EXPECT_NO_THROW(LoadScene(entry.path().string(), files));
    ++count;
  }
  EXPECT_GE(count, 3);
}

// ---- successful loads ----

TEST(JsonLoader, DefaultsWhenOnlyTheCameraIsGiven) {
  const Scene s = Load("{" + kCam + "}");
  EXPECT_EQ(s.name, "scene");  // the file's stem
  EXPECT_EQ(s.width, 600);
  EXPECT_EQ(s.height, 600);
  EXPECT_EQ(s.max_depth, 5);
  EXPECT_EQ(s.camera.up, Vec3f(0, 1, 0));
  EXPECT_EQ(s.camera.fov_degrees, 45);
  EXPECT_FALSE(s.camera.fov_between_pixel_centres);
  EXPECT_TRUE(s.camera.left_handed);
  EXPECT_EQ(s.background, RGB(0));
  EXPECT_EQ(s.ambient, RGB(1));
  EXPECT_TRUE(s.lights.empty() && s.materials.empty() && s.meshes.empty());
}

TEST(JsonLoader, CameraLightsAndMaterialValues) {
  const Scene s = Load(R"({
    "name": "n", "width": 320, "height": 200, "max_depth": 7,
    "camera": {"eye": [1, 2, 3], "look_at": [0, 0, 0], "up": [0, 0, 1], "fov": 30.5,
               "fov_between": "pixel_centers", "handedness": "right"},
    "background": [0.1, 0.2, 0.3], "ambient": [0.5, 0.25, 0],
    "lights": [{"position": [4, 5, 6]}, {"position": [-1, -2, -3], "color": [1, 0.5, 2]}],
    "materials": [
      {"name": "plain"},
      {"name": "all", "color": [0.5, 0.6, 0.7], "checker": {"color": 0.25}, "ambient": 0.2,
       "diffuse": 0.3, "specular": 0.4, "shininess": 50, "reflection": [0.1, 0.2, 0.3],
       "transmission": 0.75, "ior": 1.33, "fresnel": false}
    ]})");
  EXPECT_EQ(s.name, "n");
  EXPECT_EQ(s.width, 320);
  EXPECT_EQ(s.height, 200);
  EXPECT_EQ(s.max_depth, 7);
  EXPECT_EQ(s.camera.eye, Vec3f(1, 2, 3));
  EXPECT_EQ(s.camera.up, Vec3f(0, 0, 1));
  EXPECT_EQ(s.camera.fov_degrees, 30.5f);
  EXPECT_TRUE(s.camera.fov_between_pixel_centres);
  EXPECT_FALSE(s.camera.left_handed);
  EXPECT_EQ(s.background, RGB(0.1f, 0.2f, 0.3f));
  EXPECT_EQ(s.ambient, RGB(0.5f, 0.25f, 0));
  ASSERT_EQ(s.lights.size(), 2u);
  EXPECT_EQ(s.lights[0].color, RGB(1));
  EXPECT_EQ(s.lights[1].position, Vec3f(-1, -2, -3));
  EXPECT_EQ(s.lights[1].color, RGB(1, 0.5f, 2));
  ASSERT_EQ(s.materials.size(), 2u);
  ExpectSameMaterial(s.materials[0], [] {
    Material m;
    m.name = "plain";
    return m;
  }());
  const Material& m = s.materials[1];
  EXPECT_EQ(m.pigment.color, RGB(0.5f, 0.6f, 0.7f));
  EXPECT_EQ(m.pigment.checker_other, RGB(0.25f));
  EXPECT_EQ(m.pigment.cell, 1);
  EXPECT_EQ(m.ambient, 0.2f);
  EXPECT_EQ(m.diffuse, 0.3f);
  EXPECT_EQ(m.specular, 0.4f);
  EXPECT_EQ(m.shininess, 50);
  EXPECT_EQ(m.reflection, RGB(0.1f, 0.2f, 0.3f));
  EXPECT_EQ(m.transmission, RGB(0.75f));
  EXPECT_EQ(m.ior, 1.33f);
  EXPECT_FALSE(m.fresnel);
}

TEST(JsonLoader, SpheresCylindersAndCones) {
  const Scene s = Load(WithObjects(R"(
    {"type": "sphere", "center": [1, 2, 3], "radius": 0.5, "material": "m", "inside_only": true},
    {"type": "cylinder", "base": [0, 0, 0], "apex": [0, 2, 0], "radius": 0.25, "material": "m"},
    {"type": "cone", "base": [1, 0, 0], "base_radius": 1, "apex": [1, 3, 0], "apex_radius": 0,
     "material": "m", "inside_only": false})"));
  ASSERT_EQ(s.spheres.size(), 1u);
  EXPECT_EQ(s.spheres[0].center, Vec3f(1, 2, 3));
  EXPECT_EQ(s.spheres[0].radius, 0.5f);
  EXPECT_TRUE(s.spheres[0].inside_only);
  ASSERT_EQ(s.cones.size(), 2u);
  EXPECT_EQ(s.cones[0].base_radius, 0.25f);
  EXPECT_EQ(s.cones[0].apex_radius, 0.25f);
  EXPECT_EQ(s.cones[0].apex, Vec3f(0, 2, 0));
  EXPECT_EQ(s.cones[1].base_radius, 1);
  EXPECT_EQ(s.cones[1].apex_radius, 0);
  EXPECT_FALSE(s.cones[1].inside_only);
}

TEST(JsonLoader, MeshWithNormalsPolygonFacesAndFaceMaterials) {
  const Scene s = Load("{" + kCam + R"(,
    "materials": [{"name": "a"}, {"name": "b"}],
    "objects": [
      {"type": "mesh", "name": "m1", "vertices": [[0,0,0], [1,0,0], [1,1,0], [0,1,0], [0,0,1]],
       "normals": [[0,0,1], [0,0,1], [0,0,1], [0,0,1], [1,0,0]],
       "faces": [[0, 1, 2, 3], [0, 1, 4]], "face_materials": ["b", "a"]},
      {"type": "polygon", "name": "p", "vertices": [[0,0,5], [2,0,5], [3,1,5], [2,2,5], [0,2,5]],
       "normals": [[0,0,-1], [0,0,-1], [0,0,-1], [0,0,-1], [0,0,-1]], "material": "b"}
    ]})");
  ASSERT_EQ(s.meshes.size(), 2u);
  const TriangleMesh& m = s.meshes[0];
  EXPECT_EQ(m.name, "m1");
  EXPECT_EQ(m.positions.size(), 5u);
  EXPECT_EQ(m.normals[4], Vec3f(1, 0, 0));
  EXPECT_EQ(m.indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3, 0, 1, 4}));
  EXPECT_EQ(m.face_materials, (std::vector<MaterialId>{1, 1, 0}));
  const TriangleMesh& p = s.meshes[1];
  EXPECT_EQ(p.name, "p");
  EXPECT_EQ(p.indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3, 0, 3, 4}));
  EXPECT_EQ(p.material, 1u);
  EXPECT_TRUE(p.face_materials.empty());
  EXPECT_EQ(p.normals.size(), 5u);
}

TEST(JsonLoader, MaterialsMayFollowTheObjectsThatNameThem) {
  const Scene s = Load("{" + kCam + R"(, "objects": [{"type": "sphere", "center": [0,0,3],
    "radius": 1, "material": "late"}], "materials": [{"name": "late"}]})");
  EXPECT_EQ(s.spheres[0].material, 0u);
}

TEST(JsonLoader, CommentsAndBomAndUtf8) {
  const Scene s = Load("\xEF\xBB\xBF{\"comment\": \"caf\xC3\xA9\", " + kCam + "}");
  EXPECT_EQ(s.camera.look_at, Vec3f(0, 0, 1));
}

TEST(JsonLoader, FloatsRoundLikeCppLiterals) {
  // Rounded through double first, 1.00000005960464477539 would become 1 + 2^-23, not 1.
  // The largest float goes to a Phong exponent: a colour that bright is refused (lights and
  // backgrounds past Scene::kBrightestSurface would overflow their sums).
  const Scene s = Load("{" + kCam + R"(, "background": [0.1, 1.00000005960464477539, 0.5],
      "materials": [{"name": "m", "shininess": 3.4028235e38}]})");
  EXPECT_EQ(s.background, RGB(0.1f, 1.00000005960464477539f, 0.5f));
  EXPECT_EQ(s.materials.at(0).shininess, 3.4028235e38f);
}

// ---- includes ----

const char* kTriangleObj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
const char* kSphereNff = "l 1 2 3\nf 1 0 0 0.5 0.5 10 0 1\ns 0 0 0 1\n";

TEST(JsonInclude, PlacesFilesWithTransformsAndTakesLightsOnRequest) {
  const Scene s = Load("{" + kCam + R"(, "lights": [{"position": [9, 9, 9]}], "objects": [
      {"type": "include", "file": "parts/tri.obj", "transform": {"translate": [10, 0, 0]}},
      {"type": "include", "file": "ball.nff", "lights": true,
       "transform": [{"scale": 2}, {"rotate": {"axis": [0, 0, 1], "degrees": 90}},
                     {"matrix": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 5], [0, 0, 0, 1]]}]},
      {"type": "include", "file": "ball.nff"}
    ]})",
                       {{"dir/parts/tri.obj", kTriangleObj}, {"dir/ball.nff", kSphereNff}});
  ASSERT_EQ(s.meshes.size(), 1u);
  EXPECT_EQ(s.meshes[0].positions[1], Vec3f(11, 0, 0));
  ASSERT_EQ(s.spheres.size(), 2u);
  EXPECT_NEAR(s.spheres[0].radius, 2, 1e-6);
  EXPECT_NEAR(s.spheres[0].center.z, 5, 1e-6);
  EXPECT_EQ(s.spheres[1].radius, 1);
  ASSERT_EQ(s.lights.size(), 2u);  // the scene's own, then the first ball file's
  // (1, 2, 3) scaled by 2, turned 90 degrees about z, lifted by 5.
  EXPECT_NEAR(s.lights[1].position.x, -4, 1e-5);
  EXPECT_NEAR(s.lights[1].position.y, 2, 1e-5);
  EXPECT_NEAR(s.lights[1].position.z, 11, 1e-5);
  EXPECT_GE(s.materials.size(), 2u);
}

// JSON colours are linear and taken as written; the NFF and MTL files a scene includes keep
// their own convention, sRGB display values decoded to linear.
TEST(JsonInclude, JsonColoursAreLinearIncludedFilesAreDecoded) {
  const Scene s =
      Load("{" + kCam + R"(, "background": [0.5, 0.25, 1], "ambient": 0.5,
      "lights": [{"position": [9, 9, 9], "color": 0.5}],
      "materials": [{"name": "m", "color": [0.5, 0.25, 1], "reflection": 0.5}],
      "objects": [
        {"type": "sphere", "center": [0, 0, 5], "radius": 1, "material": "m"},
        {"type": "include", "file": "ball.nff", "lights": true},
        {"type": "include", "file": "tri.obj"}
      ]})",
           {{"dir/ball.nff", "l 1 2 3 0.5 0.5 0.5\nf 0.5 0.5 0.5 0.5 0.5 10 0 1\ns 0 0 0 1\n"},
            {"dir/tri.obj", std::string("mtllib tri.mtl\nusemtl k\n") + kTriangleObj},
            {"dir/tri.mtl", "newmtl k\nKd 0.5 0.5 0.5\n"}});
  EXPECT_EQ(s.background, RGB(0.5f, 0.25f, 1));
  EXPECT_EQ(s.ambient, RGB(0.5f));
  ASSERT_EQ(s.lights.size(), 2u);
  EXPECT_EQ(s.lights[0].color, RGB(0.5f));
  EXPECT_NEAR(s.lights[1].color.r, 0.21404f, 1e-5f);  // the NFF file's
  ASSERT_EQ(s.materials.size(), 3u);
  EXPECT_EQ(s.materials[0].pigment.color, RGB(0.5f, 0.25f, 1));
  EXPECT_EQ(s.materials[0].reflection, RGB(0.5f));
  for (size_t i = 1; i < 3; ++i) {
    SCOPED_TRACE(s.materials[i].name);
    EXPECT_NEAR(s.materials[i].pigment.color.r, 0.21404f, 1e-5f);
  }
  EXPECT_EQ(s.materials[1].diffuse, 0.5f);  // NFF's Kd is a weight, not a colour
}

// A transform that takes the geometry past the range of coordinates rowtrace renders, or
// past a float's, is named at the include; so are a camera and a light beyond it.
TEST(JsonInclude, AnOverflowingTransformIsRefused) {
  const std::map<std::string, std::string> sphere = {
      {"dir/a.nff", "f 1 1 1 1 0 0 0 0\ns 0 0 0 1\n"}};
  EXPECT_EQ(ErrorOf(WithObjects(R"({"type": "include", "file": "a.nff",
                                    "transform": [{"scale": 1e30}, {"scale": 1e30}]})"),
                    sphere),
            "dir/scene.json:1:96: include: sphere 0 reaches beyond +-1e12 (the range of "
            "coordinates rowtrace renders)");
  EXPECT_NE(ErrorOf(WithObjects(R"({"type": "include", "file": "t.obj",
                                    "transform": {"translate": [0, 0, 1.5e12]}})"),
                    {{"dir/t.obj", kTriangleObj}})
                .find("include: a vertex of a mesh reaches beyond +-1e12"),
            std::string::npos);
  EXPECT_NO_THROW(Load(WithObjects(R"({"type": "include", "file": "a.nff",
                                       "transform": {"scale": 9e11}})"),
                       sphere));
  EXPECT_EQ(ErrorOf(R"({"camera": {"eye": [0, 2, -3e38], "look_at": [0, 0, 3e38]}})"),
            "dir/scene.json:1:20: camera 'eye' lies beyond +-1e12 (the range of coordinates "
            "rowtrace renders)")
      << "(before, the view direction overflowed and was called parallel to 'up')";
  EXPECT_NE(ErrorOf(WithObjects(R"({"type": "sphere", "center": [0, 0, 0], "radius": 2e12,
                                    "material": "m"})"))
                .find(": sphere reaches beyond +-1e12"),
            std::string::npos);
  EXPECT_NE(ErrorOf("{" + kCam + R"(, "lights": [{"position": [2e12, 0, 0]}]})")
                .find("light 'position' lies beyond"),
            std::string::npos);
}

TEST(JsonScene, AConeTooFlatIsRefusedAtItsApex) {
  EXPECT_EQ(ErrorOf(WithObjects(R"({"type": "cylinder", "base": [0, 0, 0], "apex": [0, 1e-9, 0],
                                    "radius": 2000, "material": "m"})")),
            "dir/scene.json:1:144: cylinder: its height, 1e-09, is under a millionth of its "
            "radius, 2000 (make a disc a polygon)");
}

TEST(JsonInclude, ErrorsPointAtTheInclude) {
  EXPECT_EQ(ErrorOf(WithObjects(R"({"type": "include", "file": "gone.obj"})")),
            "dir/scene.json:1:124: dir/gone.obj: file was not sent with the scene")
      << "(a missing file is named with the place that named it)";
  EXPECT_EQ(ErrorOf(WithObjects(R"({"type": "include", "file": "x.ply"})")),
            "dir/scene.json:1:124: include: expected a .nff or .obj file, not 'x.ply'");
  EXPECT_EQ(
      ErrorOf(
          WithObjects(R"({"type": "include", "file": "b.nff", "transform": {"scale": [1, 2, 1]}})"),
          {{"dir/b.nff", kSphereNff}})
          .rfind("dir/scene.json:1:146: ", 0),
      0u)
      << "(a sphere cannot be stretched)";
  EXPECT_EQ(
      ErrorOf(
          WithObjects(
              R"({"type": "include", "file": "t.obj", "transform": {"scale": 2, "translate": [1, 0, 0]}})"),
          {{"dir/t.obj", kTriangleObj}}),
      "dir/scene.json:1:159: one operation per transform step: put 'translate' in a step of "
      "its own (steps apply in array order)");
  EXPECT_EQ(
      ErrorOf(
          WithObjects(
              R"({"type": "include", "file": "t.obj", "transform": {"matrix": [[1,0,0,0],[0,1,0,0],[0,0,0,0]]}})"),
          {{"dir/t.obj", kTriangleObj}}),
      "dir/scene.json:1:157: matrix is singular");
}

TEST(JsonInclude, MissingFileOnDiskIsNamedWhereItWasNamed) {
  const fs::path dir = fs::temp_directory_path() / ("rowtrace_json_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "s.json").string();
  std::ofstream(path) << "{" << kCam
                      << ",\n \"objects\": [{\"type\": \"include\", \"file\": \"gone.obj\"}]}";
  SceneFiles files;
  std::string message;
  try {
    LoadScene(path, files);
  } catch (const InputError& e) {
    message = e.what();
  }
  fs::remove_all(dir);
  EXPECT_EQ(message, path + ":2:42: " + (dir / "gone.obj").string() +
                         ": cannot open: No such file or directory");
}

// ---- errors, with their exact locations ----

TEST(JsonErrors, SyntaxError) {
  EXPECT_EQ(ErrorOf("{\n  \"camera\": {\n    \"eye\": [0, 0 0]\n  }\n}"),
            "dir/scene.json:3:18: syntax error while parsing array - unexpected number literal; "
            "expected ']'");
  EXPECT_EQ(ErrorOf("{\n  \"a\": tru\n}"),
            "dir/scene.json:2:8: syntax error while parsing value - invalid literal");
  EXPECT_EQ(ErrorOf("[1,,2]"),
            "dir/scene.json:1:4: syntax error while parsing value - unexpected ','; expected '[', "
            "'{', or a literal");
  EXPECT_EQ(ErrorOf("{\"a\": 1} x"),
            "dir/scene.json:1:10: syntax error while parsing value - invalid literal");
  // Inside a string the offending character itself is named.
  EXPECT_EQ(ErrorOf("{\"s\": \"ab\\q\"}"),
            "dir/scene.json:1:11: syntax error while parsing value - invalid string: forbidden "
            "character after backslash; last read: '\"ab\\q'");
}

TEST(JsonErrors, ColumnsCountCharactersNotBytes) {
  EXPECT_EQ(ErrorOf("{\"comment\": \"\xC3\xA9\xC3\xA9\", \"x\": 1}"),
            "dir/scene.json:1:19: unknown key 'x' in scene (known: name, width, height, max_depth, "
            "camera, background, ambient, lights, ambient_occlusion, materials, objects, frames, "
            "fps)");
}

TEST(JsonErrors, EmptyAndTruncatedFiles) {
  EXPECT_EQ(ErrorOf(""),
            "dir/scene.json:1:1: syntax error while parsing value - unexpected end of input; "
            "expected '[', '{', or a literal");
  EXPECT_EQ(ErrorOf("{\n  \"camera\": {\"eye\": [0, 0, 0],\n"),
            "dir/scene.json:3:1: syntax error while parsing object key - unexpected end of input; "
            "expected string literal");
  EXPECT_EQ(ErrorOf("{\"name\": \"whit"),
            "dir/scene.json:1:15: syntax error while parsing value - invalid string: missing "
            "closing quote; last read: '\"whit'");
}

TEST(JsonErrors, UnknownKey) {
  EXPECT_EQ(
      ErrorOf("{\n  \"camera\": {\"eye\": [0, 0, 0], \"look_at\": [0, 0, 1], \"fvo\": 40}\n}"),
      "dir/scene.json:2:54: unknown key 'fvo' in camera; did you mean 'fov'? (known: eye, "
      "look_at, up, fov, fov_between, handedness, aperture, focal_distance)");
  EXPECT_EQ(
      ErrorOf(WithObjects(
          R"({"type": "sphere", "center": [0,0,3], "radius": 1, "material": "m", "color": 1})")),
      "dir/scene.json:1:164: unknown key 'color' in sphere (known: type, center, radius, "
      "material, inside_only, animate)");
}

TEST(JsonErrors, DuplicateKey) {
  EXPECT_EQ(ErrorOf("{" + kCam + ",\n \"camera\": {}}"),
            "dir/scene.json:2:2: duplicate key 'camera' (first at 1:2)");
}

TEST(JsonErrors, WrongType) {
  EXPECT_EQ(ErrorOf(R"({"camera": {"eye": [0, 0, 0], "look_at": "north"}})"),
            "dir/scene.json:1:42: look_at: expected an array of 3 numbers, found a string");
  EXPECT_EQ(ErrorOf(R"({"camera": {"eye": [0, 0], "look_at": [0, 0, 1]}})"),
            "dir/scene.json:1:20: eye: expected an array of 3 numbers, found 2 elements");
  EXPECT_EQ(ErrorOf(R"({"camera": {"eye": [0, true, 0], "look_at": [0, 0, 1]}})"),
            "dir/scene.json:1:24: eye[1]: expected a number, found a boolean");
  EXPECT_EQ(ErrorOf("{" + kCam + R"(, "width": 600.5})"),
            "dir/scene.json:1:63: width: expected an integer, found 600.5");
  EXPECT_EQ(ErrorOf("{" + kCam + R"(, "lights": {}})"),
            "dir/scene.json:1:64: lights: expected an array, found an object");
  EXPECT_EQ(
      ErrorOf(WithObjects(
          R"({"type": "sphere", "center": [0,0,3], "radius": 1, "material": "m", "inside_only": 1})")),
      "dir/scene.json:1:179: inside_only: expected a boolean, found a number");
  EXPECT_EQ(ErrorOf("[]"), "dir/scene.json:1:1: a scene file holds one JSON object, not an array");
}

TEST(JsonErrors, MissingRequiredField) {
  EXPECT_EQ(ErrorOf("{}"), "dir/scene.json:1:1: scene: missing required key 'camera'");
  EXPECT_EQ(ErrorOf(R"({"camera": {"eye": [0, 0, 0]}})"),
            "dir/scene.json:1:12: camera: missing required key 'look_at'");
  EXPECT_EQ(ErrorOf(WithObjects(R"({"type": "sphere", "center": [0,0,3], "material": "m"})")),
            "dir/scene.json:1:96: sphere: missing required key 'radius'");
  EXPECT_EQ(ErrorOf(WithObjects(R"({"center": [0,0,3]})")),
            "dir/scene.json:1:96: object: missing required key 'type'");
  EXPECT_EQ(ErrorOf(WithObjects(R"({"type": "mesh", "vertices": [], "faces": []})")),
            "dir/scene.json:1:96: mesh: give either 'material' or 'face_materials'");
}

TEST(JsonErrors, UnknownMaterial) {
  EXPECT_EQ(ErrorOf(WithObjects(R"({"type": "sphere", "center": [0,0,3], "radius": 1,
      "material": "mirorr"})")),
            "dir/scene.json:2:19: unknown material 'mirorr' (defined: m)");
  EXPECT_EQ(
      ErrorOf("{" + kCam + R"(, "materials": [{"name": "mirror"}], "objects": [
      {"type": "sphere", "center": [0,0,3], "radius": 1, "material": "mirorr"}]})"),
      "dir/scene.json:2:70: unknown material 'mirorr'; did you mean 'mirror'? (defined: mirror)");
  EXPECT_EQ(ErrorOf("{" + kCam + R"(, "materials": [{"name": "a"}, {"name": "a"}]})"),
            "dir/scene.json:1:92: duplicate material name 'a'");
}

TEST(JsonErrors, UnknownObjectType) {
  EXPECT_EQ(ErrorOf(WithObjects(R"({"type": "spere"})")),
            "dir/scene.json:1:105: type: unknown value 'spere'; did you mean 'sphere'? (expected "
            "one of: sphere, cylinder, cone, mesh, polygon, include)");
}

TEST(JsonErrors, OutOfRangeValues) {
  EXPECT_EQ(ErrorOf(WithObjects(
                R"({"type": "sphere", "center": [0,0,3], "radius": -1, "material": "m"})")),
            "dir/scene.json:1:144: radius must be greater than 0, not -1");
  EXPECT_EQ(ErrorOf("{" + kCam + R"(, "materials": [{"name": "glass", "ior": 0}]})"),
            "dir/scene.json:1:93: ior must be greater than 0, not 0");
  EXPECT_EQ(ErrorOf("{" + kCam + R"(, "materials": [{"name": "glass", "ior": -1.5}]})"),
            "dir/scene.json:1:93: ior must be greater than 0, not -1.5");
  EXPECT_EQ(ErrorOf(R"({"camera": {"eye": [0, 0, 0], "look_at": [0, 0, 1], "fov": 180}})"),
            "dir/scene.json:1:60: fov must be between 0 and 180 (exclusive), not 180");
  EXPECT_EQ(ErrorOf(R"({"camera": {"eye": [0, 0, 0], "look_at": [0, 0, 1], "fov": 0}})"),
            "dir/scene.json:1:60: fov must be between 0 and 180 (exclusive), not 0");
  EXPECT_EQ(ErrorOf("{" + kCam + R"(, "materials": [{"name": "m", "reflection": [0, 1.5, 0]}]})"),
            "dir/scene.json:1:100: reflection[1] must be from 0 to 1, not 1.5");
  EXPECT_EQ(ErrorOf("{" + kCam + R"(, "width": 0})"),
            "dir/scene.json:1:63: width must be from 1 to 32768, not 0");
  EXPECT_EQ(ErrorOf("{" + kCam + R"(, "max_depth": 65})"),
            "dir/scene.json:1:67: max_depth must be from 1 to 64, not 65");
  EXPECT_EQ(ErrorOf(R"({"camera": {"eye": [0, 0, 0], "look_at": [0, 0, 0]}})"),
            "dir/scene.json:1:42: camera 'look_at' equals 'eye'");
  EXPECT_EQ(ErrorOf(R"({"camera": {"eye": [0, 0, 0], "look_at": [0, 0, 1], "up": [0, 0, 2]}})"),
            "dir/scene.json:1:59: camera 'up' is zero or parallel to the view direction");
  EXPECT_EQ(
      ErrorOf(WithObjects(
          R"({"type": "mesh", "vertices": [[0,0,0]], "faces": [[0, 1, 0]], "material": "m"})")),
      "dir/scene.json:1:150: faces[0]: vertex index 1 is not an integer from 0 to 0");
  EXPECT_EQ(
      ErrorOf(WithObjects(
          R"({"type": "polygon", "vertices": [[0,0,0],[2,0,0],[1,0.5,0],[1,2,0]], "material": "m"})")),
      "dir/scene.json:1:128: polygon is not convex");
}

TEST(JsonErrors, NanLikeInput) {
  const std::string head =
      R"({"camera": {"eye": [0, 0, 0], "look_at": [0, 0, 1], "fov": )";  // the value starts at
                                                                         // column 60
  EXPECT_EQ(ErrorOf(head + "NaN}}"),
            "dir/scene.json:1:60: syntax error while parsing value - invalid literal");
  EXPECT_EQ(ErrorOf(head + "Infinity}}"),
            "dir/scene.json:1:60: syntax error while parsing value - invalid literal");
  EXPECT_EQ(ErrorOf(head + "-Infinity}}"),
            "dir/scene.json:1:60: syntax error while parsing value - invalid number; expected "
            "digit after '-'");
  EXPECT_EQ(ErrorOf(head + "\"nan\"}}"),
            "dir/scene.json:1:60: fov: expected a number, found a string");
  EXPECT_EQ(ErrorOf(head + "1e999}}"), "dir/scene.json:1:60: number 1e999 is out of range");
  EXPECT_EQ(ErrorOf(head + "1e39}}"),
            "dir/scene.json:1:60: fov: 1e39 is out of range of a 32-bit float");
}

TEST(JsonErrors, DeepNestingIsAnErrorNotACrash) {
  EXPECT_EQ(ErrorOf(std::string(100000, '[')),
            "dir/scene.json:1:65: nesting deeper than 64 levels");
  EXPECT_EQ(ErrorOf("{\"a\":" + std::string(100000, '[')),
            "dir/scene.json:1:69: nesting deeper than 64 levels");
}

TEST(JsonErrors, HugeArrayOfTheWrongThingStopsAtTheFirst) {
  std::string text = "{" + kCam + R"(, "lights": [)";
  for (int i = 0; i < 200000; ++i) text += "1,";
  text += "1]}";
  EXPECT_EQ(ErrorOf(text), "dir/scene.json:1:65: light: expected an object, found a number");
}

// ---- the format's vocabulary: used, tested and documented ----

// A scene using every key of every kind of object.
// A 2x1 PNG, black then white.
std::string kBlackWhitePng() {
  std::string out;
  const unsigned char texels[6] = {0, 0, 0, 255, 255, 255};
  stbi_write_png_to_func(
      [](void* context, void* data, int size) {
        static_cast<std::string*>(context)->append(static_cast<const char*>(data),
                                                   static_cast<size_t>(size));
      },
      &out, 2, 1, 3, texels, 6);
  return out;
}

// An image pigment is projected along z from its unit square, placed by its transform.
TEST(JsonLoader, ImagePigmentProjectsTheImageThroughItsTransform) {
  const Scene s = Load("{" + kCam + R"(, "materials": [{"name": "m", "image": {"file": "img.png",
      "transform": [{"scale": 2}, {"translate": [1, 0, 0]}]}}]})",
                       {{"dir/img.png", kBlackWhitePng()}});
  ASSERT_EQ(s.textures.size(), 1u);
  EXPECT_EQ(s.textures[0].name, "dir/img.png");
  const Pigment& p = s.materials.at(0).pigment;
  ASSERT_EQ(p.image, 0);
  // The square spans x in [1, 3], y in [0, 2]; z does not matter.
  auto color_at = [&](Vec3f pos) {
    const TexCoord t = p.ImageCoordAt(pos);
    return s.textures[0].ColorAt(t.u, t.v);
  };
  EXPECT_EQ(color_at(Vec3f(1.5f, 1, 7)), RGB(0));
  EXPECT_EQ(color_at(Vec3f(2.5f, 0.5f, -3)), RGB(1));
  EXPECT_EQ(color_at(Vec3f(3.5f, 2.5f, 0)), RGB(0));  // the image repeats
  EXPECT_EQ(ErrorOf("{" + kCam + R"(, "materials": [{"name": "m",
      "image": {"file": "gone.png"}}]})"),
            "dir/scene.json:2:25: dir/gone.png: file was not sent with the scene");
  EXPECT_EQ(ErrorOf("{" + kCam + R"(, "materials": [{"name": "m",
      "image": {"file": "img.png", "transform": {"scale": [1, 1, 0]}}}]})",
                    {{"dir/img.png", kBlackWhitePng()}}),
            "dir/scene.json:2:59: scale by zero flattens the model");
  EXPECT_EQ(ErrorOf("{" + kCam + R"(, "materials": [{"name": "m", "checker": {"color": 0},
      "image": {"file": "img.png"}}]})",
                    {{"dir/img.png", kBlackWhitePng()}}),
            "dir/scene.json:2:16: a material has an 'image' or a 'checker', not both");
}

const char* kEveryKey = R"({
  "comment": "every key",
  "name": "all", "width": 64, "height": 48, "max_depth": 3, "frames": 3, "fps": 24,
  "camera": {"eye": [0, 2, -8], "look_at": [0, 0, 0], "up": [0, 1, 0], "fov": 50,
             "fov_between": "edges", "handedness": "left", "aperture": 0.1, "focal_distance": 8},
  "background": 0.2, "ambient": [1, 1, 1],
  "ambient_occlusion": {"samples": 8, "distance": 4, "color": 0.8, "direct_scale": 0.7},
  "lights": [{"position": [5, 5, -5], "color": 0.9},
             {"position": [0, 5, 0], "radius": 0.5, "samples": 4},
             {"position": [0, 6, 0], "edges": [[1, 0, 0], [0, 0, 1]]}],
  "materials": [
    {"name": "a", "color": 0.5, "checker": {"color": 0.1, "cell": 2}, "ambient": 0.1,
     "diffuse": 0.6, "specular": 0.3, "shininess": 20, "reflection": 0.2,
     "transmission": 0.1, "ior": 1.2, "fresnel": true},
    {"name": "b", "image": {"file": "img.png", "transform": {"scale": 2}}}
  ],
  "objects": [
    {"type": "sphere", "center": [0, 1, 0], "radius": 1, "material": "a", "inside_only": false,
     "animate": {"translate": {"interpolation": "catmull-rom",
                               "keys": [{"frame": 1, "value": [0, 0, 0]}, {"frame": 3, "value": [0, 1, 0]}]},
                 "rotate": {"axis": [0, 1, 0], "keys": [{"frame": 2, "value": 45}]},
                 "scale": {"keys": [{"frame": 1, "value": 1}, {"frame": 3, "value": 1.5}]}}},
    {"type": "cylinder", "base": [2, 0, 0], "apex": [2, 2, 0], "radius": 0.2, "material": "b",
     "inside_only": false, "animate": {"translate": {"keys": [{"frame": 1, "value": [0, 0, 0]}, {"frame": 3, "value": [0, 1, 0]}]}}},
    {"type": "cone", "base": [-2, 0, 0], "base_radius": 0.5, "apex": [-2, 2, 0], "apex_radius": 0,
     "material": "b", "inside_only": false, "animate": {"translate": {"keys": [{"frame": 1, "value": [0, 0, 0]}, {"frame": 3, "value": [0, 1, 0]}]}}},
    {"type": "mesh", "name": "m", "vertices": [[0,0,0], [1,0,0], [0,0,1]],
     "normals": [[0,1,0], [0,1,0], [0,1,0]], "faces": [[0, 2, 1]], "material": "a",
     "animate": {"translate": {"keys": [{"frame": 1, "value": [0, 0, 0]}, {"frame": 3, "value": [0, 1, 0]}]}}},
    {"type": "mesh", "vertices": [[0,0,0], [1,0,0], [0,0,1]], "faces": [[0, 2, 1]],
     "face_materials": ["b"]},
    {"type": "polygon", "name": "p", "vertices": [[-5,0,-5], [5,0,-5], [5,0,5], [-5,0,5]],
     "normals": [[0,1,0], [0,1,0], [0,1,0], [0,1,0]], "material": "b", "animate": {"translate": {"keys": [{"frame": 1, "value": [0, 0, 0]}, {"frame": 3, "value": [0, 1, 0]}]}}},
    {"type": "include", "file": "tri.obj", "lights": false, "animate": {"translate": {"keys": [{"frame": 1, "value": [0, 0, 0]}, {"frame": 3, "value": [0, 1, 0]}]}},
     "transform": [{"translate": [0, 1, 0]}, {"scale": [1, 2, 1]},
                   {"rotate": {"axis": [0, 1, 0], "degrees": 30}},
                   {"matrix": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0]]}]}
  ]
})";

TEST(JsonKeys, EveryKeyOfTheFormatIsExercised) {
  std::set<std::string> used;
  Load(kEveryKey, {{"dir/tri.obj", kTriangleObj}, {"dir/img.png", kBlackWhitePng()}}, &used);
  std::set<std::string> all = {"*.comment"};
  for (const auto& kind : JsonSceneKeys())
    for (const auto& key : kind.keys) all.insert(kind.kind + "." + key);
  std::vector<std::string> unused, unknown;
  for (const auto& k : all)
    if (!used.count(k)) unused.push_back(k);
  for (const auto& k : used)
    if (!all.count(k)) unknown.push_back(k);
  EXPECT_TRUE(unused.empty()) << "keys no test reads: " << ::testing::PrintToString(unused);
  EXPECT_TRUE(unknown.empty()) << "keys read but not listed: " << ::testing::PrintToString(unknown);
}

TEST(JsonKeys, EveryKeyIsDocumented) {
  const std::string doc = ReadText(kRepo + "/docs/scene-format.md");
  ASSERT_FALSE(doc.empty());
  for (const auto& kind : JsonSceneKeys())
    for (const auto& key : kind.keys)
      EXPECT_NE(doc.find("`" + key + "`"), std::string::npos) << kind.kind << "." << key;
  EXPECT_NE(doc.find("`comment`"), std::string::npos);
}

}  // namespace
}  // namespace rowtrace

namespace rowtrace {
namespace {

constexpr const char* kCameraOnly = R"("camera": {"eye": [0, 0, -5], "look_at": [0, 0, 0]})";

// The message's tail: what is wrong, after "file:line:column: ".
std::string WhatOf(const std::string& more) {
  const std::string e = ErrorOf(std::string("{") + kCameraOnly + ", " + more + "}");
  const size_t colon = e.find(": ");
  return colon == std::string::npos ? e : e.substr(colon + 2);
}

TEST(JsonEffects, AreaLightsAmbientOcclusionAndTheLensAreRead) {
  const Scene s = Load(std::string("{") +
                       R"("camera": {"eye": [0, 0, -5], "look_at": [0, 0, 0], "aperture": 0.2},
      "ambient_occlusion": {"samples": 12, "color": [0.5, 0.6, 0.7]},
      "lights": [{"position": [0, 5, 0], "radius": 0.5},
                 {"position": [0, 6, 0], "edges": [[1, 0, 0], [0, 0, 2]], "samples": 9}]})");
  EXPECT_EQ(s.camera.aperture, 0.2f);
  EXPECT_EQ(s.camera.focal_distance, 5.0f);  // at look_at, by default
  EXPECT_EQ(s.occlusion.samples, 12);
  EXPECT_EQ(s.occlusion.color, RGB(0.5f, 0.6f, 0.7f));
  EXPECT_EQ(s.occlusion.direct_scale, 1.0f);
  ASSERT_EQ(s.lights.size(), 2u);
  EXPECT_EQ(s.lights[0].kind, LightKind::kSphere);
  EXPECT_EQ(s.lights[0].samples, 16);
  EXPECT_EQ(s.lights[1].kind, LightKind::kQuad);
  EXPECT_EQ(s.lights[1].edge2, Vec3f(0, 0, 2));
  EXPECT_EQ(s.lights[1].samples, 9);
}

TEST(JsonEffects, ImpossibleEffectsAreRefusedWithTheirPlace) {
  EXPECT_EQ(WhatOf(R"("lights": [{"position": [0, 5, 0], "samples": 4}])"),
            "light 'samples' needs a 'radius' or 'edges'");
  EXPECT_EQ(
      WhatOf(R"("lights": [{"position": [0, 5, 0], "radius": 1, "edges": [[1,0,0],[0,1,0]]}])"),
      "a light has a 'radius' (a sphere) or 'edges' (a quad), not both");
  EXPECT_EQ(WhatOf(R"("lights": [{"position": [0, 5, 0], "edges": [[1,0,0],[2,0,0]]}])"),
            "light 'edges' are parallel or zero");
  EXPECT_EQ(WhatOf(R"("lights": [{"position": [0, 5, 0], "edges": [[1,0,0]]}])"),
            "light 'edges': expected 2 vectors, found 1");
  EXPECT_EQ(WhatOf(R"("lights": [{"position": [0, 5, 0], "radius": 0}])").substr(0, 15),
            "light 'radius' ");
  EXPECT_EQ(WhatOf(R"("ambient_occlusion": {"distance": 3})").substr(0, 30),
            "ambient_occlusion: missing req");
  EXPECT_NE(WhatOf(R"("ambient_occlusion": {"samples": 5000})").find("4096"), std::string::npos);
  EXPECT_EQ(WhatOf(R"("ambient_occlusion": {"samples": 4, "distance": 0})").substr(0, 32),
            "ambient_occlusion 'distance' mus");
  EXPECT_EQ(
      ErrorOf(R"({"camera": {"eye": [0, 0, -5], "look_at": [0, 0, 0], "focal_distance": 3}})"),
      "dir/scene.json:1:72: camera 'focal_distance' needs an 'aperture' above 0");
}

}  // namespace
}  // namespace rowtrace
