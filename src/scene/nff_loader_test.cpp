#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "accel/accel.h"
#include "accel/parallel.h"
#include "core/color.h"
#include "core/error.h"
#include "image/image_io.h"
#include "render/renderer.h"
#include "scene/load_scene.h"
#include "scene/mesh_import.h"

namespace rowtrace {
namespace {

namespace fs = std::filesystem;

// A folder of its own under the system temp dir, removed with the fixture.
class NffTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           (std::string("rowtrace_nff_") + info->name() + "_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p.string();
  }

  // Loads `text` as a whole scene (view required), collecting nothing.
  Scene Load(const std::string& text) {
    SceneFiles files;
    return LoadNffScene(Write("scene.nff", text), files);
  }

  Scene Import(const std::string& text, std::vector<std::string>* warnings = nullptr) {
    SceneFiles files;
    ImportOptions options;
    options.warnings = warnings;
    return ImportNff(Write("scene.nff", text), files, options);
  }

  // The message of the InputError that loading `text` throws, path stripped to "scene.nff".
  std::string ErrorOf(const std::string& text) {
    SceneFiles files;
    const std::string path = Write("scene.nff", text);
    try {
      LoadNffScene(path, files);
    } catch (const InputError& e) {
      EXPECT_EQ(e.exit_code(), 2);
      std::string m = e.what();
      const size_t at = m.find(path);
      if (at != std::string::npos) m.replace(at, path.size(), "scene.nff");
      return m;
    }
    ADD_FAILURE() << "no error for:\n" << text.substr(0, 200);
    return "";
  }

  fs::path dir_;
};

const char* kView = "v\nfrom 0 -10 0\nat 0 0 0\nup 0 0 1\nangle 40\nhither 0.1\nresolution 64 48\n";

// The sRGB decoding curve (IEC 61966-2-1), written out here rather than taken from
// core/color so that a wrong curve there cannot pass.
float Linear(double display) {
  return static_cast<float>(display <= 0.04045 ? display / 12.92
                                               : std::pow((display + 0.055) / 1.055, 2.4));
}
RGB Linear(double r, double g, double b) { return RGB(Linear(r), Linear(g), Linear(b)); }

void ExpectRgbNear(const RGB& got, const RGB& want) {
  EXPECT_NEAR(got.r, want.r, 1e-6f * std::max(1.0f, want.r));
  EXPECT_NEAR(got.g, want.g, 1e-6f * std::max(1.0f, want.g));
  EXPECT_NEAR(got.b, want.b, 1e-6f * std::max(1.0f, want.b));
}

TEST_F(NffTest, ViewSetsCameraAndSize) {
  const Scene s = Load(kView);
  EXPECT_EQ(s.camera.eye, Vec3f(0, -10, 0));
  EXPECT_EQ(s.camera.look_at, Vec3f(0, 0, 0));
  EXPECT_EQ(s.camera.up, Vec3f(0, 0, 1));
  EXPECT_FLOAT_EQ(s.camera.fov_degrees, 40);
  EXPECT_TRUE(s.camera.fov_between_pixel_centres);
  EXPECT_FALSE(s.camera.left_handed);
  EXPECT_EQ(s.width, 64);
  EXPECT_EQ(s.height, 48);
  EXPECT_EQ(s.max_depth, 5);
  EXPECT_EQ(s.ambient, RGB(0));
}

TEST_F(NffTest, BackgroundAndLights) {
  const Scene s =
      Load(std::string(kView) + "b 0.1 0.2 0.3\nl 1 2 3\nl 4 5 6 0.5 0.25 1\nl 7 8 9\n");
  ExpectRgbNear(s.background, Linear(0.1, 0.2, 0.3));  // colours are sRGB display values
  ASSERT_EQ(s.lights.size(), 3u);
  const float share = 1.0f / std::sqrt(3.0f);  // an intensity, not a colour: not decoded
  EXPECT_EQ(s.lights[0].position, Vec3f(1, 2, 3));
  EXPECT_EQ(s.lights[0].color, RGB(share));
  ExpectRgbNear(s.lights[1].color, Linear(0.5, 0.25, 1));  // its own colour, not scaled
  EXPECT_EQ(s.lights[2].position, Vec3f(7, 8, 9));
  EXPECT_EQ(s.lights[2].color, RGB(share));
}

TEST_F(NffTest, FillMapsToWhittedMaterial) {
  const Scene s = Load(std::string(kView) + "f 1 0.5 0.25 0.7 0.3 20 0.4 1.5\ns 0 0 0 1\n");
  ASSERT_EQ(s.materials.size(), 1u);
  const Material& m = s.materials[0];
  ExpectRgbNear(m.pigment.color, Linear(1, 0.5, 0.25));
  EXPECT_FLOAT_EQ(m.diffuse, 0.7f);
  EXPECT_FLOAT_EQ(m.specular, 0.3f);
  EXPECT_EQ(m.reflection, RGB(0.3f));
  EXPECT_FLOAT_EQ(m.shininess, 20);
  EXPECT_EQ(m.transmission, RGB(0.4f));
  EXPECT_FLOAT_EQ(m.ior, 1.5f);
  EXPECT_FLOAT_EQ(m.ambient, 0);
  EXPECT_FALSE(m.fresnel);
}

TEST_F(NffTest, FillColourIsDecodedButItsWeightsAreNot) {
  const Scene s = Load(std::string(kView) + "f 0.5 0 1 0.5 0.5 0.5 0.5 1.5\ns 0 0 0 1\n");
  ASSERT_EQ(s.materials.size(), 1u);
  const Material& m = s.materials[0];
  EXPECT_NEAR(m.pigment.color.r, 0.21404f, 1e-5f);
  EXPECT_EQ(m.pigment.color.g, 0);
  EXPECT_EQ(m.pigment.color.b, 1);
  EXPECT_EQ(m.diffuse, 0.5f);
  EXPECT_EQ(m.specular, 0.5f);
  EXPECT_EQ(m.reflection, RGB(0.5f));
  EXPECT_EQ(m.shininess, 0.5f);
  EXPECT_EQ(m.transmission, RGB(0.5f));
  EXPECT_EQ(m.ior, 1.5f);
}

TEST_F(NffTest, ColoursOutsideZeroToOneExtendTheCurve) {
  const Scene s = Load(std::string(kView) + "l 0 0 0 2 1 0.04\nb -0.5 0 0\n");
  ASSERT_EQ(s.lights.size(), 1u);
  ExpectRgbNear(s.lights[0].color, Linear(2, 1, 0.04));  // brighter than white stays so
  EXPECT_NEAR(s.background.r, -Linear(0.5), 1e-6f);
  EXPECT_EQ(ErrorOf(std::string(kView) + "l 0 0 0 1 1e17 1\n"),
            "scene.nff:8:11: light green is too large for a colour: '1e17'");
}

// Positions past the range rowtrace renders (where a triangle's products overflow a
// float) are named at their line, as a malformed number would be.
TEST_F(NffTest, PositionsBeyondTheCoordinateRangeAreRefused) {
  const std::string fill = "f 1 1 1 1 0 0 0 0\n";
  EXPECT_EQ(ErrorOf(std::string(kView) + fill + "p 3\n0 0 0\n1 0 0\n0 2e12 0\n"),
            "scene.nff:12:3: polygon vertex lies beyond +-1e12 (the range of coordinates "
            "rowtrace renders)");
  EXPECT_EQ(ErrorOf(std::string(kView) + fill + "s 0 0 0 1.5e12\n"),
            "scene.nff:9:1: sphere reaches beyond +-1e12 (the range of coordinates rowtrace "
            "renders)");
  EXPECT_EQ(ErrorOf(std::string(kView) + "l 0 0 -5e12\n").substr(0, 33),
            "scene.nff:8:7: light position lie");
  EXPECT_NO_THROW(Load(std::string(kView) + fill + "s 0 0 0 9e11\n"));
}

// A cone flatter than a millionth (height over radius) is refused at its line: its
// quadratic loses the answer, and rendered it striped, or crashed.
TEST_F(NffTest, AConeTooFlatIsRefused) {
  const std::string fill = "f 1 1 1 1 0 0 0 0\n";
  EXPECT_EQ(ErrorOf(std::string(kView) + fill + "c\n0 0 0 100000\n0 1e-30 0 0\n"),
            "scene.nff:9:1: cone: its height, 1e-30, is under a millionth of its radius, 100000 "
            "(make a disc a polygon)");
  EXPECT_NO_THROW(Load(std::string(kView) + fill + "c\n0 0 0 1000\n0 0.002 0 0\n"));
}

TEST_F(NffTest, IdenticalFillsShareAMaterial) {
  const Scene s = Load(std::string(kView) +
                       "f 1 0 0 1 0 1 0 1\ns 0 0 0 1\nf 0 1 0 1 0 1 0 1\ns 3 0 0 1\n"
                       "f 1 0 0 1 0 1 0 1\ns 6 0 0 1\n");
  EXPECT_EQ(s.materials.size(), 2u);
  ASSERT_EQ(s.spheres.size(), 3u);
  EXPECT_EQ(s.spheres[0].material, s.spheres[2].material);
  EXPECT_NE(s.spheres[0].material, s.spheres[1].material);
}

TEST_F(NffTest, SpheresAndInsideOnly) {
  const Scene s = Load(std::string(kView) + "f 1 1 1 1 0 1 0 1\ns 1 2 3 0.5\ns 0 0 0 -2\n");
  ASSERT_EQ(s.spheres.size(), 2u);
  EXPECT_EQ(s.spheres[0].center, Vec3f(1, 2, 3));
  EXPECT_FLOAT_EQ(s.spheres[0].radius, 0.5f);
  EXPECT_FALSE(s.spheres[0].inside_only);
  EXPECT_FLOAT_EQ(s.spheres[1].radius, 2);
  EXPECT_TRUE(s.spheres[1].inside_only);
  s.Validate();
}

TEST_F(NffTest, ConesCylindersAndInsideOnly) {
  const Scene s = Load(std::string(kView) +
                       "f 1 1 1 1 0 1 0 1\n"
                       "c\n0 0 0 1\n0 0 2 0.5\n"       // truncated cone
                       "c 0 0 0 1 0 0 2 1\n"           // cylinder, on one line
                       "c\n1 1 1 -0.5\n1 1 3 -0.25\n"  // inside only
                       "c\n0 0 0 1\n0 0 1 0\n");       // pointed cone
  ASSERT_EQ(s.cones.size(), 4u);
  EXPECT_EQ(s.cones[0].base, Vec3f(0, 0, 0));
  EXPECT_FLOAT_EQ(s.cones[0].base_radius, 1);
  EXPECT_EQ(s.cones[0].apex, Vec3f(0, 0, 2));
  EXPECT_FLOAT_EQ(s.cones[0].apex_radius, 0.5f);
  EXPECT_FALSE(s.cones[0].inside_only);
  EXPECT_FLOAT_EQ(s.cones[1].apex_radius, 1);
  EXPECT_TRUE(s.cones[2].inside_only);
  EXPECT_FLOAT_EQ(s.cones[2].base_radius, 0.5f);
  EXPECT_FLOAT_EQ(s.cones[2].apex_radius, 0.25f);
  EXPECT_FLOAT_EQ(s.cones[3].apex_radius, 0);
  s.Validate();
}

TEST_F(NffTest, PolygonsAreFanTriangulatedIntoOneMeshPerMaterial) {
  const Scene s = Load(std::string(kView) +
                       "f 1 1 1 1 0 1 0 1\n"
                       "p 3\n0 0 0\n1 0 0\n0 1 0\n"
                       "p 5\n0 0 1\n1 0 1\n2 1 1\n1 2 1\n0 1 1\n"
                       "f 1 0 0 1 0 1 0 1\n"
                       "p 4\n0 0 2\n1 0 2\n1 1 2\n0 1 2\n"
                       "f 1 1 1 1 0 1 0 1\n"
                       "p 3\n0 0 3\n1 0 3\n0 1 3\n");
  ASSERT_EQ(s.meshes.size(), 2u);
  const TriangleMesh& white = s.meshes[0];
  const TriangleMesh& red = s.meshes[1];
  EXPECT_EQ(white.TriangleCount(), 1u + 3u + 1u);
  EXPECT_EQ(red.TriangleCount(), 2u);
  EXPECT_TRUE(white.normals.empty());
  EXPECT_NE(white.material, red.material);
  // The pentagon's fan keeps the vertex order: (0 1 2) (0 2 3) (0 3 4) after the triangle.
  const std::vector<uint32_t> want = {0, 1, 2, 3, 4, 5, 3, 5, 6, 3, 6, 7, 8, 9, 10};
  EXPECT_EQ(white.indices, want);
  EXPECT_EQ(white.positions[5], Vec3f(2, 1, 1));
  s.Validate();
}

TEST_F(NffTest, PatchesAreSmoothWithUnitNormals) {
  const Scene s = Load(std::string(kView) +
                       "f 1 1 1 1 0 1 0 1\n"
                       "pp 3\n0 0 0 0 0 2\n1 0 0 0 0.5 1\n0 1 0 0 0 1\n"
                       "p 3\n0 0 0\n1 0 0\n0 1 0\n");
  ASSERT_EQ(s.meshes.size(), 2u);
  const TriangleMesh& patch = s.meshes[0];
  ASSERT_EQ(patch.normals.size(), 3u);
  EXPECT_EQ(patch.normals[0], Vec3f(0, 0, 1));
  EXPECT_NEAR(Length(patch.normals[1]), 1.0f, 1e-6f);
  EXPECT_TRUE(s.meshes[1].normals.empty());
  s.Validate();
}

TEST_F(NffTest, AnyWhitespaceLayoutAndComments) {
  const Scene s = Load(
      "# a comment\r\n"
      "v from 0 -10 0 at 0 0 0 up 0 0 1 angle 40 hither 0.1 resolution 8 8 # trailing comment\r\n"
      "\t\tf 1 1 1\t1 0 1 0 1\r\n"
      "s\n  1\n  2\n  3\n  +4e-1\n"
      "p 3 0 0 0 1 0 0 0 1 0\n"
      "l 1 1 1");  // no final newline
  ASSERT_EQ(s.spheres.size(), 1u);
  EXPECT_EQ(s.spheres[0].center, Vec3f(1, 2, 3));
  EXPECT_FLOAT_EQ(s.spheres[0].radius, 0.4f);
  EXPECT_EQ(s.TriangleCount(), 1u);
  ASSERT_EQ(s.lights.size(), 1u);
  EXPECT_EQ(s.width, 8);
}

TEST_F(NffTest, ObjectBeforeAnyFillGetsDefaultAndOneWarning) {
  std::vector<std::string> warnings;
  const Scene s = Import("s 0 0 0 1\ns 1 0 0 1\n", &warnings);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("scene.nff:1:1: object before any fill"), std::string::npos)
      << warnings[0];
  EXPECT_EQ(s.materials.size(), 1u);
  s.Validate();
}

TEST_F(NffTest, DegeneratePolygonsAreSkippedWithOneWarning) {
  std::vector<std::string> warnings;
  const Scene s =
      Import(std::string(kView) +
                 "f 1 1 1 1 0 1 0 1\n"
                 "p 3\n0 0 0\n1 0 0\n2 0 0\n"         // collinear (line 9)
                 "p 3\n0 0 0\n0 0 0\n0 0 0\n"         // one point
                 "p 4\n0 0 0\n1 0 0\n1 0 0\n0 1 0\n"  // repeated vertex: one triangle left
                 "p 3\n0 0 0\n1 0 0\n0 1 0\n",
             &warnings);
  EXPECT_EQ(s.TriangleCount(), 2u);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("scene.nff:9: skipped 2 polygons of zero area"), std::string::npos)
      << warnings[0];
  s.Validate();
}

TEST_F(NffTest, ImportWithoutViewIsAllowedButLoadNeedsOne) {
  EXPECT_NO_THROW(Import("f 1 1 1 1 0 1 0 1\ns 0 0 0 1\n"));
  EXPECT_EQ(ErrorOf("f 1 1 1 1 0 1 0 1\ns 0 0 0 1\n"), "scene.nff: no view ('v') in the file");
}

// ---- hostile input: every error names file:line:column, nothing crashes ----

TEST_F(NffTest, ErrorUnknownKeywordHasLocation) {
  EXPECT_EQ(
      ErrorOf(std::string(kView) + "f 1 1 1 1 0 1 0 1\n  sphere 0 0 0 1\n"),
      "scene.nff:9:3: unknown NFF keyword 'sphere' (known: v b l f c s p pp, and # comments)");
}

TEST_F(NffTest, ErrorBadNumberHasLocation) {
  EXPECT_EQ(ErrorOf(std::string(kView) + "s 0 0 zero 1\n"),
            "scene.nff:8:7: expected a number (sphere centre), got 'zero'");
}

TEST_F(NffTest, ErrorNanAndInfinity) {
  EXPECT_EQ(ErrorOf(std::string(kView) + "s 0 nan 0 1\n"),
            "scene.nff:8:5: sphere centre is not finite: 'nan'");
  EXPECT_EQ(ErrorOf(std::string(kView) + "s 0 0 0 inf\n"),
            "scene.nff:8:9: sphere radius is not finite: 'inf'");
  EXPECT_EQ(ErrorOf(std::string(kView) + "l 1e39 0 0\n"),
            "scene.nff:8:3: light position is too large for a float: '1e39'");
  EXPECT_EQ(ErrorOf(std::string(kView) + "l 1e999 0 0\n"),
            "scene.nff:8:3: light position is not finite: '1e999'");
  EXPECT_NE(ErrorOf("v from 0 0 0 at 1 0 0 up 0 0 1 angle -nan hither 1 resolution 2 2")
                .find("view angle is not finite"),
            std::string::npos);
}

TEST_F(NffTest, ErrorHugePolygonCountIsRefusedBeforeAllocating) {
  EXPECT_EQ(ErrorOf(std::string(kView) + "f 1 1 1 1 0 1 0 1\np 2000000000\n0 0 0\n1 0 0\n0 1 0\n"),
            "scene.nff:9:3: polygon claims 2000000000 vertices, more than the 19 bytes left in the "
            "file can hold");
  EXPECT_NE(ErrorOf(std::string(kView) + "pp 99999999999999999999999\n").find("out of range"),
            std::string::npos);
  EXPECT_EQ(ErrorOf(std::string(kView) + "p -5\n"),
            "scene.nff:8:3: polygon needs at least 3 vertices, got -5");
  EXPECT_EQ(ErrorOf(std::string(kView) + "p 2\n0 0 0\n1 0 0\n"),
            "scene.nff:8:3: polygon needs at least 3 vertices, got 2");
  EXPECT_EQ(ErrorOf(std::string(kView) + "p 3.5\n"),
            "scene.nff:8:3: expected an integer (polygon vertex count), got '3.5'");
}

TEST_F(NffTest, ErrorHugeResolution) {
  EXPECT_EQ(
      ErrorOf(
          "v\nfrom 0 -10 0\nat 0 0 0\nup 0 0 1\nangle 40\nhither 0.1\nresolution 100000 100000\n"),
      "scene.nff:7:12: resolution width must be 1 to 32768");
  EXPECT_EQ(ErrorOf("v\nfrom 0 -10 0\nat 0 0 0\nup 0 0 1\nangle 40\nhither 0.1\nresolution 64 0\n"),
            "scene.nff:7:15: resolution height must be 1 to 32768");
}

TEST_F(NffTest, ErrorBadView) {
  EXPECT_EQ(ErrorOf("v\nfrom 0 0 0\nat 0 0 1\nup 0 0 1\nangle 40\nhither 0\nresolution 8 8\n"),
            "scene.nff:4:1: view 'up' is zero or parallel to the direction from 'from' to 'at'");
  EXPECT_EQ(ErrorOf("v\nfrom 0 0 0\nat 0 0 1\nup 0 1 0\nangle 180\nhither 0\nresolution 8 8\n"),
            "scene.nff:5:1: view angle must be in (0, 180) degrees");
  EXPECT_EQ(ErrorOf("v\nfrom 0 0 0\nat 0 0 0\nup 0 1 0\nangle 40\nhither 0\nresolution 8 8\n"),
            "scene.nff:1:1: view 'from' and 'at' are the same point");
  EXPECT_EQ(ErrorOf("v\nfrom 0 0 0\nlookat 0 0 1\n"),
            "scene.nff:3:1: expected 'at' in the view, got 'lookat'");
  EXPECT_EQ(ErrorOf(std::string(kView) + kView),
            "scene.nff:8:1: a second view ('v'); the first is at line 1");
}

TEST_F(NffTest, ErrorTruncatedFile) {
  EXPECT_EQ(ErrorOf(std::string(kView) + "f 1 1 1 1 0 1 0 1\np 3\n0 0 0\n1 0 0\n  0 1"),
            "scene.nff:12:6: unexpected end of file: expected polygon vertex");
  EXPECT_EQ(ErrorOf(std::string(kView) + "s 0 0 0"),
            "scene.nff:8:8: unexpected end of file: expected sphere radius");
  EXPECT_EQ(ErrorOf("v\nfrom 0 0 0\n"),
            "scene.nff:3:1: unexpected end of file: expected 'at' in the view");
  EXPECT_EQ(
      ErrorOf(std::string(kView) + "pp 3\n0 0 0 0 0 1\n"),
      "scene.nff:8:4: patch claims 3 vertices, more than the 13 bytes left in the file can hold");
  EXPECT_EQ(ErrorOf(std::string(kView) + "pp 3\n0 0 0 0 0 1\n" + std::string(30, ' ')),
            "scene.nff:10:31: unexpected end of file: expected patch vertex");
}

TEST_F(NffTest, ErrorBadShapes) {
  const std::string f = std::string(kView) + "f 1 1 1 1 0 1 0 1\n";
  EXPECT_EQ(ErrorOf(f + "s 0 0 0 0\n"), "scene.nff:9:1: sphere radius is zero");
  EXPECT_EQ(ErrorOf(f + "c 0 0 0 1 0 0 1 -1\n"),
            "scene.nff:9:1: cone radii must not have opposite signs (negative for both means "
            "inside only)");
  EXPECT_EQ(ErrorOf(f + "c 0 0 0 1 0 0 0 1\n"),
            "scene.nff:9:1: cone base and apex are the same point");
  EXPECT_EQ(ErrorOf(f + "c 0 0 0 0 0 0 1 0\n"), "scene.nff:9:1: cone radii are both zero");
  EXPECT_EQ(ErrorOf(f + "pp 3\n0 0 0 0 0 0\n1 0 0 0 0 1\n0 1 0 0 0 1\n"),
            "scene.nff:10:6: patch vertex normal has zero length");
  EXPECT_EQ(ErrorOf(std::string(kView) + "f 1 1 1 1 0 1 0.5 0\n"),
            "scene.nff:8:1: fill index of refraction must be positive for a transparent fill");
}

TEST_F(NffTest, ErrorBinaryGarbage) {
  std::string garbage =
      "\x7f"
      "ELF\x02\x01\x01";
  garbage += std::string("\0\0\0\xff\xfe", 5);
  EXPECT_EQ(ErrorOf(garbage),
            "scene.nff:1:1: unknown NFF keyword '\\x7fELF\\x02\\x01\\x01\\x00\\x00\\x00\\xff\\xfe' "
            "(known: v b l f c s p pp, and # comments)");
  // A long token is shortened in the message.
  const std::string msg = ErrorOf(std::string(1000, 'x'));
  EXPECT_LT(msg.size(), 150u);
}

TEST_F(NffTest, ErrorMissingFile) {
  SceneFiles files;
  EXPECT_THROW(LoadNffScene((dir_ / "none.nff").string(), files), InputError);
}

TEST_F(NffTest, CommandLineExitsWith2AndLocation) {
  const std::string path = Write("bad.nff", std::string(kView) + "s 0 0 0\n");
  const std::string log = (dir_ / "log.txt").string();
  const std::string cmd = std::string(ROWTRACE_BINARY) + " render " + path + " -q -o " +
                          (dir_ / "out.png").string() + " 2>" + log;
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  std::ifstream in(log);
  const std::string err((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(err.find("bad.nff:9:1: unexpected end of file: expected sphere radius"),
            std::string::npos)
      << err;
}

// The bytes of a binary 8-bit PPM ("P6 w h 255"), checked against the size asked for.
std::vector<uint8_t> ReadPpmBytes(const std::string& path, int width, int height) {
  std::ifstream in(path, std::ios::binary);
  std::string magic;
  int w = 0, h = 0, maxval = 0;
  in >> magic >> w >> h >> maxval;
  in.get();  // the one whitespace byte after the header
  EXPECT_EQ(magic, "P6");
  EXPECT_EQ(w, width);
  EXPECT_EQ(h, height);
  EXPECT_EQ(maxval, 255);
  std::vector<uint8_t> bytes(static_cast<size_t>(width) * height * 3);
  in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  EXPECT_EQ(in.gcount(), static_cast<std::streamsize>(bytes.size()));
  return bytes;
}

// What Tachyon and POV-Ray show for SPD's backgrounds: the background's display value
// itself, round(255 b), in every pixel that sees nothing. Rendered by the command line,
// with antialiasing and an object (behind the camera) and a light in the scene.
TEST_F(NffTest, PixelsSeeingOnlyTheBackgroundAreItsDisplayValue) {
  const int width = 7, height = 5;
  for (const std::string background : {
           "0.078 0.361 0.753",  // the SPD scenes' blue
           "0.2 0.4 0.6",
           "0 1 0.02",  // the ends of the range, and the curve's linear segment
       }) {
    SCOPED_TRACE(background);
    std::array<double, 3> b{};
    std::istringstream(background) >> b[0] >> b[1] >> b[2];
    const std::string scene =
        Write("bg.nff", "v from 0 0 0 at 0 0 1 up 0 1 0 angle 40 hither 0 resolution 7 5\nb " +
                            background + "\nl 0 5 -5\nf 1 0 0 1 0 1 0 1\ns 0 0 -10 1\n");
    const std::string ppm = (dir_ / "bg.ppm").string(), png = (dir_ / "bg.png").string();
    for (const std::string& out : {ppm, png}) {
      const std::string cmd =
          std::string(ROWTRACE_BINARY) + " render " + scene + " --aa 4 -q -o " + out;
      ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    }
    const std::array<long, 3> want = {std::lround(255 * b[0]), std::lround(255 * b[1]),
                                      std::lround(255 * b[2])};
    const std::vector<uint8_t> bytes = ReadPpmBytes(ppm, width, height);
    for (size_t i = 0; i < bytes.size(); ++i)
      ASSERT_EQ(long{bytes[i]}, want[i % 3]) << "PPM pixel " << i / 3 << " channel " << i % 3;
    const Image image = ReadImage(png);  // 8-bit codes decoded; encoding gives them back
    ASSERT_EQ(image.width(), width);
    ASSERT_EQ(image.height(), height);
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) {
        const Display8 got = ToDisplay8(image.at(x, y));
        ASSERT_EQ(long{got.r}, want[0]) << "PNG pixel " << x << "," << y;
        ASSERT_EQ(long{got.g}, want[1]) << "PNG pixel " << x << "," << y;
        ASSERT_EQ(long{got.b}, want[2]) << "PNG pixel " << x << "," << y;
      }
  }
}

// ---- Haines' Standard Procedural Databases ----

std::string Spd(const std::string& name) {
  return std::string(ROWTRACE_SOURCE_DIR) + "/scenes/spd/" + name;
}

TEST(NffSpd, Balls) {
  SceneFiles files;
  const Scene b2 = LoadNffScene(Spd("balls-2.nff"), files);
  EXPECT_EQ(b2.spheres.size(), 91u);
  const Scene b4 = LoadNffScene(Spd("balls-4.nff"), files);
  EXPECT_EQ(b4.spheres.size(), 7381u);
  EXPECT_EQ(b4.lights.size(), 3u);
  EXPECT_EQ(b4.lights[0].color, RGB(1.0f / std::sqrt(3.0f)));
  ASSERT_EQ(b4.meshes.size(), 1u);  // the floor
  EXPECT_EQ(b4.meshes[0].TriangleCount(), 2u);
  EXPECT_EQ(b4.width, 512);
  ExpectRgbNear(b4.background, Linear(0.078, 0.361, 0.753));
  EXPECT_EQ(b4.camera.eye, Vec3f(2.1f, 1.3f, 1.7f));
  b4.Validate();
}

TEST(NffSpd, TeapotPolygonCounts) {
  SceneFiles files;
  const Scene t3 = LoadNffScene(Spd("teapot-3.nff"), files);
  // 9 checker squares (p 4: two triangles each) in two materials, and 552 triangular patches.
  ASSERT_EQ(t3.meshes.size(), 3u);
  size_t flat = 0, smooth = 0;
  for (const auto& m : t3.meshes) (m.normals.empty() ? flat : smooth) += m.TriangleCount();
  EXPECT_EQ(flat, 18u);
  EXPECT_EQ(smooth, 552u);
  EXPECT_EQ(t3.TriangleCount(), 570u);
  EXPECT_EQ(t3.lights.size(), 2u);
  t3.Validate();
  const Scene t2 = LoadNffScene(Spd("teapot-2.nff"), files);
  EXPECT_EQ(t2.TriangleCount(), 8u + 240u);
  t2.Validate();
}

TEST(NffSpd, Balls2RendersWithoutNaN) {
  SceneFiles files;
  const Scene s = LoadScene(Spd("balls-2.nff"), files);
  const FloatModeGuard float_mode;
  const Accel accel(s);
  RenderSettings rs;
  rs.width = 48;
  rs.height = 48;
  rs.max_depth = s.max_depth;
  const Renderer renderer(s, accel, rs);
  RayStats stats;
  std::vector<int> xs(rs.width);
  for (int x = 0; x < rs.width; ++x) xs[x] = x;
  std::vector<PixelResult> row(rs.width);
  int hits = 0;
  for (int y = 0; y < rs.height; ++y) {
    renderer.TracePixels(y, xs.data(), rs.width, row.data(), &stats);
    for (const auto& px : row) {
      ASSERT_TRUE(px.color.IsFinite()) << "row " << y;
      if (px.object != kNoObject) ++hits;
    }
  }
  EXPECT_EQ(stats.non_finite, 0u);
  EXPECT_GT(hits, rs.width * rs.height / 4);  // the floor and the flake fill much of the frame
  EXPECT_GT(stats.secondary, 0u);             // the balls reflect
}

}  // namespace
}  // namespace rowtrace
