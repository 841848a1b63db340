#include <gtest/gtest.h>

#include <cstring>
#include <map>
#include <random>
#include <string>
#include <string_view>

#include "core/error.h"
#include "scene/mesh_import.h"
#include "scene/obj_geometry.h"

namespace rowtrace {
namespace {

// A mesh in the forms big files use and some they rarely do: numbers written every way
// the plain reader accepts, relative and absolute indices, quads, normals on some shapes,
// `o` and `g` names, comments, blank lines and all three line breaks.
std::string VariedObj(unsigned seed, int blocks) {
  std::mt19937 rng(seed);
  auto number = [&] {
    const char* forms[] = {"%.6f", "%.9g", "%.3e", "%g", "%.0f", "%.12f", "%+.4f", "%.2E"};
    std::uniform_real_distribution<double> value(-3000, 3000);
    double v = value(rng);
    if (rng() % 5 == 0) v *= 1e-6;
    char buf[64];
    std::snprintf(buf, sizeof buf, forms[rng() % 8], v);
    std::string s = buf;
    if (rng() % 9 == 0 && s.rfind("0.", 0) == 0) s.erase(0, 1);  // ".5" as well as "0.5"
    return s;
  };
  const char* breaks[] = {"\n", "\r\n", "\r"};
  std::string text = "# varied\n";
  auto add = [&](std::initializer_list<std::string_view> parts) {
    for (std::string_view p : parts) text += p;
  };
  long vertices = 0, normals = 0;
  for (int b = 0; b < blocks; ++b) {
    const char* br = breaks[rng() % 3];
    const std::string id = std::to_string(b);
    if (b % 3 == 1) add({"o  object ", id, br});
    if (b % 3 == 2) add({"g part\t", id, "  side", br});
    for (int i = 0; i < 8; ++i) add({"v ", number(), " ", number(), "\t", number(), "  ", br});
    vertices += 8;
    const bool smooth = b % 2 == 0;
    if (smooth) {
      for (int i = 0; i < 8; ++i) add({"vn ", number(), " ", number(), " ", number(), br});
      normals += 8;
    }
    add({"vt 0.5 0.5", br, "s 1", br, br});
    for (int f = 0; f < 6; ++f) {
      text += "f";
      const int corners = 3 + static_cast<int>(rng() % 3);
      for (int c = 0; c < corners; ++c) {
        const long v = vertices - 8 + static_cast<long>(rng() % 8);  // 0-based, in this block
        const bool relative = rng() % 2;
        add({" ", std::to_string(relative ? v - vertices : v + 1)});
        if (smooth)
          add({"/", rng() % 2 ? "1" : "", "/", std::to_string(normals - 8 + (v % 8) + 1)});
      }
      text += br;
    }
  }
  return text;
}

Scene Import(const std::string& text, std::vector<std::string>* warnings = nullptr) {
  SceneFiles files({{"m.obj", text}});
  ImportOptions options;
  options.warnings = warnings;
  return ImportObj("m.obj", files, options);
}

// Every field of the meshes and materials, bit for bit.
void ExpectSameScene(const Scene& a, const Scene& b) {
  ASSERT_EQ(a.materials.size(), b.materials.size());
  for (size_t i = 0; i < a.materials.size(); ++i)
    EXPECT_EQ(a.materials[i].name, b.materials[i].name);
  ASSERT_EQ(a.meshes.size(), b.meshes.size());
  auto same_bytes = [](const auto& x, const auto& y) {
    // memcmp must not see the null data() of an empty vector.
    return x.size() == y.size() &&
           (x.empty() || std::memcmp(x.data(), y.data(), x.size() * sizeof(x[0])) == 0);
  };
  for (size_t i = 0; i < a.meshes.size(); ++i) {
    const TriangleMesh &m = a.meshes[i], &n = b.meshes[i];
    EXPECT_EQ(m.name, n.name);
    EXPECT_TRUE(same_bytes(m.positions, n.positions)) << m.name;
    EXPECT_TRUE(same_bytes(m.normals, n.normals)) << m.name;
    EXPECT_EQ(m.indices, n.indices) << m.name;
    EXPECT_EQ(m.material, n.material);
    EXPECT_EQ(m.face_materials, n.face_materials);
  }
}

void ExpectSameGeometry(const ObjGeometry& a, const ObjGeometry& b) {
  EXPECT_EQ(a.vertices, b.vertices);
  EXPECT_EQ(a.normals, b.normals);
  EXPECT_EQ(a.corner_vertex, b.corner_vertex);
  EXPECT_EQ(a.corner_normal, b.corner_normal);
  EXPECT_EQ(a.face_size, b.face_size);
  ASSERT_EQ(a.shapes.size(), b.shapes.size());
  for (size_t i = 0; i < a.shapes.size(); ++i) {
    EXPECT_EQ(a.shapes[i].name, b.shapes[i].name);
    EXPECT_EQ(a.shapes[i].first_face, b.shapes[i].first_face);
    EXPECT_EQ(a.shapes[i].face_count, b.shapes[i].face_count);
    EXPECT_EQ(a.shapes[i].corner_count, b.shapes[i].corner_count);
  }
}

TEST(ObjPlainParser, ChunkedParseGivesTheSingleChunkResult) {
  const std::string text = VariedObj(1, 300);
  const std::optional<ObjGeometry> whole = ParsePlainObj(text, {}, text.size() + 1);
  ASSERT_TRUE(whole.has_value());
  EXPECT_EQ(whole->vertices.size(), 3u * 8 * 300);
  EXPECT_GT(whole->shapes.size(), 100u);
  // Chunks of a few lines: shapes and relative indices cross chunk boundaries.
  for (size_t chunk : {size_t{1}, size_t{97}, size_t{4096}}) {
    size_t last_report = 0;
    const std::optional<ObjGeometry> chunked = ParsePlainObj(
        text, [&](size_t parsed) { last_report = std::max(last_report, parsed); }, chunk);
    ASSERT_TRUE(chunked.has_value()) << chunk;
    ExpectSameGeometry(*whole, *chunked);
    EXPECT_EQ(last_report, text.size());
  }
}

TEST(ObjPlainParser, ReadsAsTinyObjLoaderDoes) {
  for (unsigned seed = 1; seed <= 8; ++seed) {
    const std::string text = VariedObj(seed, 40);
    ASSERT_TRUE(ParsePlainObj(text).has_value());
    // A statement tinyobjloader ignores sends the same text down the tinyobjloader path.
    const std::string declined = text + "\nbevel off\n";
    ASSERT_FALSE(ParsePlainObj(declined).has_value());
    std::vector<std::string> plain_warnings, reference_warnings;
    const Scene plain = Import(text, &plain_warnings),
                reference = Import(declined, &reference_warnings);
    EXPECT_EQ(plain_warnings, reference_warnings);
    ASSERT_GT(plain.meshes.size(), 10u);
    ExpectSameScene(plain, reference);
  }
}

TEST(ObjPlainParser, DeclinesWhatItDoesNotRead) {
  for (const char* text :
       {"mtllib a.mtl\nv 0 0 0\n", "v 0 0 0\nusemtl red\n", "v 1 2\n", "v 1 2 3 4\n", "v 1x 2 3\n",
        "v 1 2 3\nv 1 2 4\nv 2 2 2\nf 1 2\n", "v 0 0 0\nf 1 2 0\n", "v 0 0 0\nf 1 2 4\n",
        "v 0 0 0\nf -2 1 1\n", "v 0 0 0\nf 1/ 1 1\n", "l 1 2\n", "v 1e 0 0\n",
        "v 0 0 0\nf 1 1 1 # corner\n", "v 0 0 0\nf 1 1 16666666666666666666666666666/1\n"})
    EXPECT_FALSE(ParsePlainObj(text).has_value()) << text;
  EXPECT_FALSE(ParsePlainObj(std::string("v 0 0 0\0\n", 10)).has_value());
}

TEST(ObjPlainParser, ProblemsInBigFilesKeepTheirLine) {
  std::string text;
  for (int i = 0; i < 3000; ++i)
    text += "v " + std::to_string(i) + " 0 " + std::to_string(i % 7) + "\n";
  for (int i = 1; i + 2 <= 3000; ++i)
    text +=
        "f " + std::to_string(i) + " " + std::to_string(i + 1) + " " + std::to_string(i + 2) + "\n";
  ASSERT_TRUE(ParsePlainObj(text).has_value());
  auto error_of = [](const std::string& t) -> std::string {
    try {
      Import(t);
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_EQ(error_of(text + "f 1 2 3001\n"),
            "m.obj:5999: face vertex index 3001 is out of range (the file has 3000)");
  std::string bad_vertex = text;
  bad_vertex.replace(bad_vertex.find("v 2000 0"), 8,
                     "v 1e99 0");  // finite as a double, not as a float
  EXPECT_EQ(error_of(bad_vertex), "m.obj:2001: vertex has a non-finite coordinate");
  std::vector<std::string> warnings;
  Import(text + "vn 0 0 0\n", &warnings);
  ASSERT_GE(warnings.size(), 1u);
  EXPECT_EQ(warnings[0],
            "m.obj:5999: normal is zero or not finite; the face's own normal is used there");
}

TEST(ObjPlainParser, SkipsZeroAreaTrianglesAsBefore) {
  std::vector<std::string> warnings;
  const Scene s = Import("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\nf 1 2 3\nf 1 2 4\n", &warnings);
  ASSERT_EQ(s.meshes.size(), 1u);
  EXPECT_EQ(s.meshes[0].TriangleCount(), 1u);
  EXPECT_EQ(s.meshes[0].positions.size(), 3u);  // the unused vertex is left out
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0], "m.obj: skipped 1 triangle of zero area");
}

}  // namespace
}  // namespace rowtrace
