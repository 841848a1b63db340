#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "core/error.h"
#include "scene/load_scene.h"
#include "scene/mesh_import.h"
#include "scene/png_bytes_test.h"

namespace rowtrace {
namespace {

Scene ImportFromMap(std::map<std::string, std::string> files_map, const std::string& path,
                    std::vector<std::string>* warnings = nullptr) {
  SceneFiles files(std::move(files_map));
  ImportOptions options;
  options.warnings = warnings;
  return ImportObj(path, files, options);
}

std::string ErrorOf(std::map<std::string, std::string> files_map, const std::string& path = "m.obj",
                    bool strict = false) {
  try {
    SceneFiles files(std::move(files_map));
    ImportOptions options;
    options.strict = strict;
    std::vector<std::string> warnings;
    options.warnings = &warnings;
    ImportObj(path, files, options);
  } catch (const InputError& e) {
    EXPECT_EQ(e.exit_code(), 2);
    return e.what();
  }
  ADD_FAILURE() << "no error";
  return "";
}

// The sRGB decoding curve (IEC 61966-2-1), written out here rather than taken from
// core/color so that a wrong curve there cannot pass: MTL colours are display values.
float Linear(double display) {
  return static_cast<float>(display <= 0.04045 ? display / 12.92
                                               : std::pow((display + 0.055) / 1.055, 2.4));
}

void ExpectRgbNear(const RGB& got, const RGB& want) {
  EXPECT_NEAR(got.r, want.r, 1e-6f);
  EXPECT_NEAR(got.g, want.g, 1e-6f);
  EXPECT_NEAR(got.b, want.b, 1e-6f);
}

const char* kCube =
    "# unit cube, quads, with a material library\n"
    "mtllib cube.mtl\n"
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
    "o cube\n"
    "usemtl red\n"
    "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\n"
    "usemtl glass\n"
    "f 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";

const char* kCubeMtl =
    "newmtl red\nKa 0.1 0.1 0.1\nKd 0.8 0.1 0.1\nKs 0.5 0.5 0.5\nNs 50\nillum 2\n"
    "newmtl glass\nKd 1 1 1\nKs 0.1 0.1 0.1\nNs 200\nNi 1.5\nd 0.2\nTf 0.9 1 0.9\nillum 7\n";

TEST(ObjLoader, QuadsWithMtl) {
  const Scene s =
      ImportFromMap({{"dir/cube.obj", kCube}, {"dir/cube.mtl", kCubeMtl}}, "dir/cube.obj");
  ASSERT_EQ(s.meshes.size(), 1u);
  const TriangleMesh& m = s.meshes[0];
  EXPECT_EQ(m.name, "cube");
  EXPECT_EQ(m.TriangleCount(), 12u);
  EXPECT_EQ(m.positions.size(), 8u);  // shared corners stay shared
  EXPECT_TRUE(m.normals.empty());
  ASSERT_EQ(m.face_materials.size(), 12u);
  ASSERT_EQ(s.materials.size(), 2u);
  const Material& red = s.materials[m.face_materials[0]];
  const Material& glass = s.materials[m.face_materials[11]];
  EXPECT_EQ(red.name, "red");
  ExpectRgbNear(red.pigment.color, RGB(Linear(0.8), Linear(0.1), Linear(0.1)));
  EXPECT_FLOAT_EQ(red.ambient, Linear(0.1));
  EXPECT_FLOAT_EQ(red.diffuse, 1);
  EXPECT_FLOAT_EQ(red.specular, Linear(0.5));
  EXPECT_FLOAT_EQ(red.shininess, 50);
  EXPECT_TRUE(red.reflection.IsBlack());  // illum 2: highlight only
  EXPECT_TRUE(red.transmission.IsBlack());
  EXPECT_EQ(glass.name, "glass");
  EXPECT_FLOAT_EQ(glass.ior, 1.5f);
  EXPECT_TRUE(glass.fresnel);  // illum 7
  ExpectRgbNear(glass.reflection, RGB(Linear(0.1)));
  EXPECT_NEAR(glass.transmission.r, 0.8f * Linear(0.9), 1e-6f);
  EXPECT_NEAR(glass.transmission.g, 0.8f, 1e-6f);
  EXPECT_NEAR(glass.diffuse, 0.2f, 1e-6f);
  s.Validate();
}

TEST(ObjLoader, IllumModelsAndDefaults) {
  const char* mtl =
      "newmtl flat\nKd 0.5 0.5 0.5\nillum 0\n"
      "newmtl matte\nKd 0.5 0.5 0.5\nKs 1 1 1\nillum 1\n"
      "newmtl mirror\nKd 0.1 0.1 0.1\nKs 0.9 0.8 0.7\nillum 3\n"
      "newmtl unsaid\nKd 0.5 0.5 0.5\nKs 0.3 0.3 0.3\nNs 0\nNi 0\n";
  std::string obj = "mtllib a.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n";
  for (const char* name : {"flat", "matte", "mirror", "unsaid"})
    obj += std::string("usemtl ") + name + "\nf 1 2 3\n";
  const Scene s = ImportFromMap({{"a.obj", obj}, {"a.mtl", mtl}}, "a.obj");
  ASSERT_EQ(s.materials.size(), 4u);
  const Material& flat = s.materials[0];
  EXPECT_FLOAT_EQ(flat.ambient, 1);
  EXPECT_FLOAT_EQ(flat.diffuse, 0);
  const Material& matte = s.materials[1];
  EXPECT_FLOAT_EQ(matte.specular, 0);
  const Material& mirror = s.materials[2];
  ExpectRgbNear(mirror.reflection, RGB(Linear(0.9), Linear(0.8), Linear(0.7)));
  const Material& unsaid = s.materials[3];  // no illum: read as 2
  EXPECT_FLOAT_EQ(unsaid.specular, Linear(0.3));
  EXPECT_FLOAT_EQ(unsaid.shininess, 1);  // Ns 0 raised to 1
  EXPECT_FLOAT_EQ(unsaid.ior, 1);        // Ni 0 read as 1
  EXPECT_TRUE(unsaid.reflection.IsBlack());
  s.Validate();
}

TEST(ObjLoader, MtlColoursAreDecodedScalarsAreNot) {
  const char* mtl =
      "newmtl m\nKa 0.5 0.5 0.5\nKd 0.5 0.02 1\nKs 0.5 0.25 0\nTf 0.5 0.5 0.5\n"
      "Ns 0.5\nNi 0.5\nd 0.5\nillum 3\n";
  const Scene s = ImportFromMap(
      {{"a.obj", "mtllib a.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl m\nf 1 2 3\n"}, {"a.mtl", mtl}},
      "a.obj");
  ASSERT_EQ(s.materials.size(), 1u);
  const Material& m = s.materials[0];
  EXPECT_NEAR(m.pigment.color.r, 0.21404f, 1e-5f);
  EXPECT_NEAR(m.pigment.color.g, 0.02f / 12.92f, 1e-7f);  // the curve's linear segment
  EXPECT_EQ(m.pigment.color.b, 1);
  EXPECT_NEAR(m.ambient, 0.21404f, 1e-5f);
  EXPECT_NEAR(m.specular, (Linear(0.5) + Linear(0.25)) / 3, 1e-6f);
  ExpectRgbNear(m.reflection, RGB(Linear(0.5), Linear(0.25), 0));
  ExpectRgbNear(m.transmission, RGB(0.5f * Linear(0.5)));  // (1 - d) x Tf: d is not a colour
  EXPECT_EQ(m.diffuse, 0.5f);
  EXPECT_EQ(m.shininess, 1);  // Ns 0.5 raised to 1
  EXPECT_EQ(m.ior, 0.5f);
}

TEST(ObjLoader, ErrorColourTooLargeToDecode) {
  EXPECT_EQ(ErrorOf({{"m.obj", "mtllib a.mtl\n"}, {"a.mtl", "newmtl big\nKd 1 1e30 1\n"}}),
            "a.mtl:1: material 'big' has a colour too large to decode");
}

TEST(ObjLoader, NgonsAndNegativeIndices) {
  const std::string obj =
      "v 0 0 0\nv 2 0 0\nv 3 1 0\nv 2 2 0\nv 0 2 0\nv -1 1 0\n"
      "f 1 2 3 4 5 6\n"  // hexagon: four triangles
      "v 0 0 1\nv 1 0 1\nv 0 1 1\n"
      "f -3 -2 -1\n";  // relative indices: the last three vertices
  const Scene s = ImportFromMap({{"n.obj", obj}}, "n.obj");
  ASSERT_EQ(s.meshes.size(), 1u);
  EXPECT_EQ(s.meshes[0].TriangleCount(), 5u);
  EXPECT_EQ(s.materials.size(), 1u);  // the default
  s.Validate();
}

TEST(ObjLoader, VertexNormalsMakeASmoothMesh) {
  const std::string obj =
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 2\nvn 0 1 1\nvt 0 0\n"
      "f 1//1 2//2 3//1\nf 1/1/1 3/1/1 2/1/1\n";
  const Scene s = ImportFromMap({{"s.obj", obj}}, "s.obj");
  ASSERT_EQ(s.meshes.size(), 1u);
  const TriangleMesh& m = s.meshes[0];
  EXPECT_EQ(m.TriangleCount(), 2u);
  ASSERT_EQ(m.normals.size(), m.positions.size());
  EXPECT_EQ(m.positions.size(), 4u);  // vertex 2 with two different normals is split
  EXPECT_EQ(m.normals[0], Vec3f(0, 0, 1));
  s.Validate();
}

TEST(ObjLoader, GroupsAndObjectsBecomeMeshes) {
  const std::string obj =
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
      "o first\nf 1 2 3\ng second\nf 1 2 4\nf 1 3 4\n";
  const Scene s = ImportFromMap({{"g.obj", obj}}, "g.obj");
  ASSERT_EQ(s.meshes.size(), 2u);
  EXPECT_EQ(s.meshes[0].name, "first");
  EXPECT_EQ(s.meshes[0].TriangleCount(), 1u);
  EXPECT_EQ(s.meshes[1].name, "second");
  EXPECT_EQ(s.meshes[1].TriangleCount(), 2u);
}

TEST(ObjLoader, DegenerateFacesSkippedWithOneWarning) {
  std::vector<std::string> warnings;
  const Scene s = ImportFromMap(
      {{"d.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nf 1 2 3\nf 1 1 4\nf 1 2 4\nf 1 2\n"}},
      "d.obj", &warnings);
  EXPECT_EQ(s.TriangleCount(), 1u);
  ASSERT_EQ(warnings.size(), 2u);
  EXPECT_EQ(warnings[0], "d.obj: skipped 2 triangles of zero area");
  EXPECT_EQ(warnings[1], "d.obj: skipped 1 face of fewer than 3 corners");
}

TEST(ObjLoader, ErrorIndexOutOfRangeHasLine) {
  EXPECT_EQ(ErrorOf({{"m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 4\n"}}),
            "m.obj:5: face vertex index 4 is out of range (the file has 3)");
  EXPECT_EQ(ErrorOf({{"m.obj", "v 0 0 0\nv 1 0 0\nf -1 -2 -3\nv 0 1 0\n"}}),
            "m.obj:3: face vertex index -3 reaches before the first (2 defined so far)");
  EXPECT_EQ(ErrorOf({{"m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n"}}),
            "m.obj:4: face vertex index 0 (OBJ counts from 1)");
  EXPECT_EQ(ErrorOf({{"m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//2 3//1\n"}}),
            "m.obj:5: face normal index 2 is out of range (the file has 1)");
  EXPECT_EQ(ErrorOf({{"m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/5 2/5 3/5\n"}}),
            "m.obj:4: face texture coordinate index 5 is out of range (the file has 0)");
  EXPECT_EQ(ErrorOf({{"m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999\n"}}),
            "m.obj:4: face vertex index 99999999999 is out of range");
  EXPECT_EQ(ErrorOf({{"m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n"}}),
            "m.obj:4: face has a bad vertex index 'x'");
}

constexpr const char* kTri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";

TEST(ObjLoader, MissingMtlIsAWarningAndTheDefaultMaterial) {
  const std::string obj = std::string("# x\nmtllib nothere.mtl\n") + kTri + "usemtl red\nf 1 2 3\n";
  std::vector<std::string> warnings;
  const Scene s = ImportFromMap({{"m.obj", obj}}, "m.obj", &warnings);
  ASSERT_EQ(warnings.size(), 2u);
  EXPECT_EQ(warnings[0],
            "m.obj:2: mtllib 'nothere.mtl': no such file; its materials are the default one");
  EXPECT_EQ(warnings[1], "m.obj:6: usemtl 'red': no such material; the default material is used");
  ASSERT_EQ(s.meshes.size(), 1u);
  EXPECT_EQ(s.materials.at(s.meshes[0].material).name, "default");
  EXPECT_EQ(ErrorOf({{"m.obj", obj}}, "m.obj", /*strict=*/true),
            "m.obj:2: mtllib 'nothere.mtl': no such file; its materials are the default one (an "
            "error with --strict)");
  SceneFiles disk;
  EXPECT_THROW(ImportObj("/nonexistent/dir/x.obj", disk), InputError);
}

TEST(ObjLoader, UnknownMaterialsWarnOncePerKind) {
  const std::string obj = std::string("mtllib a.mtl\n") + kTri +
                          "usemtl nope\nf 1 2 3\nusemtl yes\nf 1 3 2\nusemtl gone\nf 2 1 3\n";
  std::vector<std::string> warnings;
  const Scene s =
      ImportFromMap({{"m.obj", obj}, {"a.mtl", "newmtl yes\nKd 1 1 1\n"}}, "m.obj", &warnings);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0],
            "m.obj:5: usemtl 'nope': no such material; the default material is used (and 1 more "
            "like it)");
  ASSERT_EQ(s.meshes.size(), 1u);
  ASSERT_EQ(s.meshes[0].face_materials.size(), 3u);
  EXPECT_EQ(s.materials[s.meshes[0].face_materials[0]].name, "default");
  EXPECT_EQ(s.materials[s.meshes[0].face_materials[1]].name, "yes");
  EXPECT_EQ(s.materials[s.meshes[0].face_materials[2]].name, "default");
  EXPECT_EQ(ErrorOf({{"m.obj", std::string(kTri) + "usemtl Default\nf 1 2 3\n"}}, "m.obj", true),
            "m.obj:4: usemtl 'Default': there is no material library; the default material is "
            "used (an error with --strict)");
}

TEST(ObjLoader, MaterialAndTextureNamesRunToTheEndOfTheLine) {
  const std::string obj =
      std::string("mtllib a.mtl\n") + kTri + "usemtl  Hard Shiny\tPlastic  \r\nf 1 2 3\n";
  std::vector<std::string> warnings;
  const Scene s =
      ImportFromMap({{"m.obj", obj},
                     {"a.mtl", "newmtl Other\nKd 0 0 1\nnewmtl Hard Shiny\tPlastic \nKd 1 0 0\n"}},
                    "m.obj", &warnings);
  EXPECT_TRUE(warnings.empty()) << warnings[0];
  ASSERT_EQ(s.meshes.size(), 1u);
  EXPECT_EQ(s.materials.at(s.meshes[0].material).name, "Hard Shiny\tPlastic");
  EXPECT_GT(s.materials.at(s.meshes[0].material).pigment.color.r, 0.9f);
}

// `v x y z r g b`: display values, decoded, the same from both readers (a material sends
// the file to tinyobjloader); colours on some vertices only are dropped, as tinyobjloader does.
TEST(ObjLoader, VertexColoursFromBothReaders) {
  const std::string obj = "v 0 0 0 1 0 0\nv 1 0 0 0 0.5 0\nv 0 1 0 0 0 1\nf 1 2 3\n";
  std::vector<std::string> warnings;
  const Scene plain = ImportFromMap({{"m.obj", obj}}, "m.obj", &warnings);
  const Scene tiny = ImportFromMap({{"m.obj", "usemtl x\n" + obj}}, "m.obj", &warnings);
  for (const Scene* s : {&plain, &tiny}) {
    ASSERT_EQ(s->meshes.size(), 1u);
    const TriangleMesh& m = s->meshes[0];
    ASSERT_EQ(m.colors.size(), 3u);
    EXPECT_EQ(m.colors[0], RGB(1, 0, 0));
    EXPECT_FLOAT_EQ(m.colors[1].g, Linear(0.5));
    EXPECT_EQ(m.colors[2], RGB(0, 0, 1));
  }
  const Scene some =
      ImportFromMap({{"m.obj", "v 0 0 0 1 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"}}, "m.obj");
  ASSERT_EQ(some.meshes.size(), 1u);
  EXPECT_TRUE(some.meshes[0].colors.empty());
  EXPECT_EQ(ErrorOf({{"m.obj", "v 0 0 0 1 1 1\nv 1 0 0 1e30 0 0\nv 0 1 0 1 1 1\nf 1 2 3\n"}}),
            "m.obj:2: vertex has a non-finite or too large colour");
}

// map_Kd and map_d beside the MTL file, named with Windows separators and a space; both
// materials share one decoded image; a missing one is a warning and no texture.
TEST(ObjLoader, TexturesAreReadBesideTheirLibrary) {
  const std::string obj =
      "mtllib mtl/a.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n"
      "usemtl one\nf 1/1 2/2 3/3\nusemtl two\nf 1/1 3/3 2/2\nusemtl three\nf 2/2 1/1 3/3\n";
  const std::string mtl =
      "newmtl one\nKd 1 1 1\nmap_Kd .\\img\\my tex.png\n"
      "newmtl two\nKd 1 1 1\nmap_Kd img/my tex.png\nmap_d -clamp on img/my tex.png\n"
      "newmtl three\nKd 0.5 0.5 0.5\nmap_Kd .\\gone.jpg\n";
  std::vector<std::string> warnings;
  const Scene s = ImportFromMap({{"d/m.obj", obj},
                                 {"d/mtl/a.mtl", mtl},
                                 {"d/mtl/img/my tex.png", Png(1, 1, 4, {10, 20, 30, 0})}},
                                "d/m.obj", &warnings);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0],
            "d/mtl/a.mtl:10: map_Kd '.\\gone.jpg': no such file; the Kd colour is used");
  ASSERT_EQ(s.textures.size(), 1u);
  EXPECT_EQ(s.textures[0].name, "d/mtl/img/my tex.png");
  ASSERT_EQ(s.materials.size(), 3u);
  EXPECT_EQ(s.materials[0].texture, 0);
  EXPECT_EQ(s.materials[0].cutout, -1);
  EXPECT_EQ(s.materials[1].texture, 0);
  EXPECT_EQ(s.materials[1].cutout, 0);  // through tinyobjloader's name, after its options
  EXPECT_EQ(s.materials[2].texture, -1);
  ASSERT_EQ(s.meshes.size(), 1u);
  ASSERT_EQ(s.meshes[0].texcoords.size(), 3u);
  EXPECT_EQ(s.meshes[0].texcoords[1].u, 1.0f);
  EXPECT_NO_THROW(s.Validate());
}

// Text after a byte order mark (UTF-8, or UTF-16 either way round) reads as UTF-8, with
// its lines where they were.
TEST(ObjLoader, ByteOrderMarksAndUtf16) {
  const std::string obj = std::string(kTri) + "f 1 2 3\nf 1 2 9\n";
  auto utf16 = [&](bool big) {
    std::string out = big ? "\xFE\xFF" : "\xFF\xFE";
    for (char c : obj) {
      out += big ? '\0' : c;
      out += big ? c : '\0';
    }
    return out;
  };
  for (const std::string& text : {"\xEF\xBB\xBF" + obj, utf16(true), utf16(false)})
    EXPECT_EQ(ErrorOf({{"m.obj", text}}),
              "m.obj:5: face vertex index 9 is out of range (the file has 3)");
  const std::string good = std::string(kTri) + "f 1 2 3\n";
  std::string le = "\xFF\xFE";
  for (char c : good) {
    le += c;
    le += '\0';
  }
  EXPECT_EQ(ImportFromMap({{"m.obj", le}}, "m.obj").TriangleCount(), 1u);
}

TEST(ObjLoader, ZeroNormalIsReplacedByTheFaceNormal) {
  std::vector<std::string> warnings;
  const Scene s = ImportFromMap(
      {{"m.obj", std::string(kTri) + "vn 0 0 1\nvn 0 0 0\nf 1//1 2//2 3//1\nf 1//2 3//2 2//2\n"}},
      "m.obj", &warnings);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0],
            "m.obj:5: normal is zero or not finite; the face's own normal is used there");
  ASSERT_EQ(s.meshes.size(), 1u);
  const TriangleMesh& m = s.meshes[0];
  ASSERT_EQ(m.normals.size(), m.positions.size());
  // The first triangle's second corner and all of the second triangle's face their own way.
  EXPECT_EQ(m.normals[m.indices[0]].z, 1.0f);
  EXPECT_EQ(m.normals[m.indices[1]].z, 1.0f);
  for (int k = 3; k < 6; ++k) EXPECT_EQ(m.normals[m.indices[k]].z, -1.0f);
}

TEST(ObjLoader, ErrorNonFiniteValues) {
  EXPECT_EQ(ErrorOf({{"m.obj", "v 0 0 0\nv 1e999 0 0\nv 0 1 0\nf 1 2 3\n"}}),
            "m.obj:2: vertex has a non-finite coordinate");
  EXPECT_EQ(ErrorOf({{"m.obj", "v 0 0 0\nv 1 0 0\nv 0 -2e12 0\nf 1 2 3\n"}}),
            "m.obj:3: vertex lies beyond +-1e12 (the range of coordinates rowtrace renders)");
  EXPECT_EQ(ErrorOf({{"m.obj", "v 0 0 0\nvn 0 0 0\n"}}, "m.obj", true),
            "m.obj:2: normal is zero or not finite; the face's own normal is used there (an error "
            "with --strict)");
  EXPECT_EQ(ErrorOf({{"m.obj", "mtllib a.mtl\n"}, {"a.mtl", "# lib\nnewmtl bad\nKd 1e999 0 0\n"}}),
            "a.mtl:2: material 'bad' has a non-finite value");
}

// A polygon of 300 corners (more than tinyobjloader's byte holds), on both readers: a
// material sends the file to tinyobjloader.
TEST(ObjLoader, FacesOfAnySize) {
  std::string obj;
  const int n = 300;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * kPi * i / n;
    obj += "v ";
    obj += std::to_string(std::cos(a));
    obj += ' ';
    obj += std::to_string(std::sin(a));
    obj += " 0\n";
  }
  obj += "f";
  for (int i = 1; i <= n; ++i) {
    obj += ' ';
    obj += std::to_string(i);
  }
  obj += "\nf 1 2 3\n";
  for (const std::string& prefix : {std::string(), std::string("usemtl x\n")}) {
    std::vector<std::string> warnings;
    const Scene s = ImportFromMap({{"m.obj", prefix + obj}}, "m.obj", &warnings);
    ASSERT_EQ(s.meshes.size(), 1u) << prefix;
    EXPECT_EQ(s.meshes[0].TriangleCount(), static_cast<size_t>(n - 2 + 1)) << prefix;
  }
}

// Numbers as tinyobjloader and assimp read them (the number at a field's start), but not
// a field with none, nan or inf, or too few; an unknown statement is skipped with a
// warning, and a file of nothing but unknown ones is not OBJ.
TEST(ObjLoader, NumbersAndStatementsAreChecked) {
  const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  EXPECT_EQ(ImportFromMap({{"m.obj", "v 0 0 0\nv 1 0 0 # x\nv 0 1 3.1+e2\nf 1 2 3\n"}}, "m.obj")
                .TriangleCount(),
            1u);
  EXPECT_EQ(ErrorOf({{"m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 NaN\nf 1 2 3\n"}}),
            "m.obj:3: vertex has a non-finite coordinate 'NaN'");
  EXPECT_EQ(ErrorOf({{"m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 -inf\nf 1 2 3\n"}}),
            "m.obj:3: vertex has a non-finite coordinate '-inf'");
  EXPECT_EQ(ErrorOf({{"m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 z\nf 1 2 3\n"}}),
            "m.obj:3: vertex has a malformed number 'z'");
  EXPECT_EQ(ErrorOf({{"m.obj", "v 0 0 0\nv 1 0\nv 0 1 0\nf 1 2 3\n"}}),
            "m.obj:2: vertex needs 3 numbers, and has 2");
  EXPECT_EQ(ErrorOf({{"m.obj", tri + "vn 0 x 1\n"}}), "m.obj:5: normal has a malformed number 'x'");
  EXPECT_EQ(ErrorOf({{"m.obj", tri + "vt\n"}}),
            "m.obj:5: texture coordinate needs 1 number, and has 0");
  std::vector<std::string> warnings;
  EXPECT_EQ(ImportFromMap({{"m.obj", tri + "xyzzy 1\nbevel off\nxyzzy 2\n"}}, "m.obj", &warnings)
                .TriangleCount(),
            1u);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0], "m.obj:5: unknown statement 'xyzzy'; skipped (and 1 more like it)");
  EXPECT_EQ(ErrorOf({{"m.obj", tri + "xyzzy 1\n"}}, "m.obj", true),
            "m.obj:5: unknown statement 'xyzzy'; skipped (an error with --strict)");
  EXPECT_EQ(ErrorOf({{"m.obj", "# notes\nhello world\n"}}),
            "m.obj:2: not an OBJ file: no statement it knows, and 'hello' is none");
  EXPECT_EQ(ErrorOf({{"m.obj", tri + "\x89PNG\n"}}), "m.obj:5: not OBJ text: '\\x89PNG'");
}

// Binary garbage is refused as not being text, at its first NUL byte's line; the same bytes
// with the NULs made blanks are text, and whatever they hold is either read or refused with
// its place, never a crash or an unlocated message.
TEST(ObjLoader, BinaryGarbageIsRefusedWithItsPlace) {
  std::string garbage;
  for (int i = 0; i < 4096; ++i) garbage += static_cast<char>((i * 7919 + 13) & 0xff);
  const size_t nul = garbage.find('\0');
  ASSERT_NE(nul, std::string::npos);
  int line = 1;  // lines end at LF, CR LF or a lone CR
  for (size_t i = 0; i < nul; ++i)
    line += garbage[i] == '\n' || (garbage[i] == '\r' && garbage[i + 1] != '\n');
  EXPECT_EQ(ErrorOf({{"g.obj", garbage}}, "g.obj"),
            "g.obj:" + std::to_string(line) + ": not OBJ text: a NUL byte");
  std::replace(garbage.begin(), garbage.end(), '\0', ' ');
  SceneFiles files({{"g.obj", garbage}});
  try {
    std::vector<std::string> warnings;
    ImportOptions o;
    o.warnings = &warnings;
    ImportObj("g.obj", files, o).Validate();
    for (const std::string& w : warnings) EXPECT_EQ(w.rfind("g.obj:", 0), 0u) << w;
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("g.obj", 0), 0u) << e.what();
  }
}

// Found by fuzz_obj: tinyobjloader converted a skin weight's joint id of 1.9e19 to int.
TEST(ObjLoader, SkinWeightWithHugeJointIdIsIgnored) {
  static const char kCrash[] = "\no \x16\nvw 0 018888888888888888888\0\0\0\0\0\0\0\0\0\0\0l\nNu";
  const std::string crash(kCrash, sizeof kCrash - 1);
  ASSERT_EQ(crash.size(), 46u);
  // Its NUL bytes have it refused before tinyobjloader reads it; as text it still reaches
  // the joint id.
  EXPECT_EQ(ErrorOf({{"m.obj", crash}}), "m.obj:3: not OBJ text: a NUL byte");
  std::string text = crash;
  std::replace(text.begin(), text.end(), '\0', ' ');
  EXPECT_NO_THROW(ImportFromMap({{"m.obj", text}}, "m.obj").Validate());
  const Scene s =
      ImportFromMap({{"m.obj", "v 0 0 0\nv 1 0 0\nvw 0 1e30 1\nv 0 1 0\nf 1 2 3\n"}}, "m.obj");
  EXPECT_EQ(s.TriangleCount(), 1u);
}

TEST(ObjLoader, BareObjGetsCameraLightAndWarning) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("rowtrace_obj_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "l.obj").string();
  // An L-shaped pair of triangles off the origin: its bounds' centre is not its view's.
  std::ofstream(path) << "v 10 0 0\nv 14 0 0\nv 10 1 0\nv 10 0 0\nv 11 0 0\nv 10 3 -1\n"
                         "f 1 2 3\nf 4 5 6\n";
  SceneFiles files;
  testing::internal::CaptureStderr();
  const Scene s = LoadScene(path, files);
  const std::string err = testing::internal::GetCapturedStderr();
  std::filesystem::remove_all(dir);
  EXPECT_NE(err.find("warning: " + path + ": OBJ has no camera or lights"), std::string::npos)
      << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1);
  ASSERT_EQ(s.lights.size(), 1u);
  // Seen from the camera, the vertices are centred and span 80 % of a square frame in
  // their larger dimension.
  const Vec3f fwd = Normalize(s.camera.look_at - s.camera.eye);
  const Vec3f right = Normalize(Cross(fwd, s.camera.up)), up = Cross(right, fwd);
  float lo_x = INFINITY, hi_x = -INFINITY, lo_y = INFINITY, hi_y = -INFINITY;
  for (const TriangleMesh& m : s.meshes)
    for (const Vec3f& p : m.positions) {
      const Vec3f rel = p - s.camera.eye;
      const float x = Dot(rel, right) / Dot(rel, fwd), y = Dot(rel, up) / Dot(rel, fwd);
      lo_x = std::min(lo_x, x), hi_x = std::max(hi_x, x);
      lo_y = std::min(lo_y, y), hi_y = std::max(hi_y, y);
    }
  const float frame = 2 * std::tan(0.5f * s.camera.fov_degrees * kPi / 180.0f);
  EXPECT_NEAR(std::max(hi_x - lo_x, hi_y - lo_y), 0.8f * frame, 0.01f * frame);
  EXPECT_NEAR(lo_x + hi_x, 0, 0.01f * frame);
  EXPECT_NEAR(lo_y + hi_y, 0, 0.01f * frame);
}

}  // namespace
}  // namespace rowtrace
