#include "core/transform.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "scene/mesh_import.h"

namespace rowtrace {
namespace {

void ExpectNear(const Vec3f& a, const Vec3f& b, float tol = 1e-5f) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

TEST(Transform, PointsDirectionsNormals) {
  const Transform t = Transform::Translate({1, 2, 3}) * Transform::Scale(Vec3f(2, 1, 1));
  ExpectNear(t.Point({1, 1, 1}), {3, 3, 4});
  ExpectNear(t.Direction({1, 1, 1}), {2, 1, 1});  // no translation
  // The plane x + y = c has normal (1, 1, 0); scaling x by 2 makes it x/2 + y = c.
  ExpectNear(t.Normal({1, 1, 0}), Normalize(Vec3f(0.5f, 1, 0)));
  EXPECT_TRUE(t.IsAffine());
  EXPECT_FALSE(t.IsIdentity());
  EXPECT_TRUE(Transform::Identity().IsIdentity());
}

TEST(Transform, RotationIsRightHandedAndUniform) {
  const Transform r = Transform::Rotate({0, 0, 1}, 90);
  ExpectNear(r.Point({1, 0, 0}), {0, 1, 0});
  ExpectNear(r.Normal({1, 0, 0}), {0, 1, 0});
  ASSERT_TRUE(r.UniformScale().has_value());
  EXPECT_NEAR(*r.UniformScale(), 1, 1e-9);
  const Transform s = Transform::Scale(3) * r;
  EXPECT_NEAR(*s.UniformScale(), 3, 1e-9);
  EXPECT_FALSE(Transform::Scale(Vec3f(1, 2, 1)).UniformScale().has_value());
  EXPECT_NEAR(s.Determinant(), 27, 1e-9);
}

TEST(Transform, InverseAndComposition) {
  const Transform t = Transform::Translate({1, -2, 5}) * Transform::Rotate({1, 1, 0}, 33) *
                      Transform::Scale(Vec3f(2, 3, 0.5f));
  const auto inv = t.Inverse();
  ASSERT_TRUE(inv.has_value());
  ExpectNear(inv->Point(t.Point({0.3f, -4, 7})), {0.3f, -4, 7}, 1e-4f);
  EXPECT_FALSE(Transform::Scale(Vec3f(1, 0, 1)).Inverse().has_value());
}

TEST(Transform, MirrorKeepsNormalOnTheOutside) {
  const Transform m = Transform::Scale(Vec3f(-1, 1, 1));
  EXPECT_LT(m.Determinant(), 0);
  ExpectNear(m.Normal({1, 0, 0}), {-1, 0, 0});
}

TEST(Transform, FromRowMajorAndAffineCheck) {
  const Transform t = Transform::FromRowMajor({1, 0, 0, 4, 0, 1, 0, 5, 0, 0, 1, 6, 0, 0, 0, 1});
  ExpectNear(t.Point({0, 0, 0}), {4, 5, 6});
  EXPECT_TRUE(t.IsAffine());
  EXPECT_FALSE(
      Transform::FromRowMajor({1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 1, 1}).IsAffine());
}

Scene SmallScene() {
  Scene s;
  Material m;
  m.name = "a";
  s.AddMaterial(m);
  s.spheres.push_back(Sphere{{1, 0, 0}, 0.5f, 0, true});
  s.cones.push_back(Cone{{0, 0, 0}, 1, {0, 0, 1}, 0.5f, 0, false});
  TriangleMesh mesh;
  mesh.name = "tri";
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  mesh.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  mesh.indices = {0, 1, 2};
  s.meshes.push_back(mesh);
  s.lights.push_back(Light{{0, 0, 5}, RGB(1)});
  return s;
}

TEST(Transform, AppendSceneMovesEverythingAndRenumbersMaterials) {
  Scene into;
  Material first;
  first.name = "first";
  into.AddMaterial(first);
  const Scene from = SmallScene();
  const Transform t = Transform::Translate({0, 10, 0}) * Transform::Scale(2);
  AppendScene(into, from, t);
  ASSERT_EQ(into.materials.size(), 2u);
  ASSERT_EQ(into.spheres.size(), 1u);
  ExpectNear(into.spheres[0].center, {2, 10, 0});
  EXPECT_FLOAT_EQ(into.spheres[0].radius, 1);
  EXPECT_TRUE(into.spheres[0].inside_only);
  EXPECT_EQ(into.spheres[0].material, 1u);
  ExpectNear(into.cones[0].apex, {0, 10, 2});
  EXPECT_FLOAT_EQ(into.cones[0].base_radius, 2);
  ASSERT_EQ(into.meshes.size(), 1u);
  ExpectNear(into.meshes[0].positions[1], {2, 10, 0});
  ExpectNear(into.meshes[0].normals[0], {0, 0, 1});
  EXPECT_EQ(into.meshes[0].material, 1u);
  EXPECT_TRUE(into.lights.empty());  // lights only through AppendLights
  AppendLights(into, from, t);
  ExpectNear(into.lights[0].position, {0, 10, 10});
  into.Validate();
}

// Textures come along, their materials renumbered past those already in the scene; mesh
// colours and texture coordinates stay with their vertices.
TEST(Transform, AppendSceneCarriesTexturesAndVertexAttributes) {
  Texture one;
  one.name = "one";
  one.width = one.height = 1;
  one.rgba = {1, 2, 3, 255};
  Scene into;
  into.textures.push_back(one);
  Material first;
  first.texture = 0;
  into.AddMaterial(first);
  Scene from = SmallScene();
  Texture two = one;
  two.name = "two";
  from.textures.push_back(two);
  from.materials[0].texture = 0;
  from.materials[0].cutout = 0;
  from.materials[0].pigment.image = 0;
  TriangleMesh& m = from.meshes[0];
  m.colors.assign(m.positions.size(), RGB(0.5f));
  m.texcoords.assign(m.positions.size(), TexCoord{0.25f, 0.75f});
  AppendScene(into, from, Transform::Translate({1, 0, 0}));
  ASSERT_EQ(into.textures.size(), 2u);
  EXPECT_EQ(into.textures[1].name, "two");
  EXPECT_EQ(into.materials[0].texture, 0);
  EXPECT_EQ(into.materials[1].texture, 1);
  EXPECT_EQ(into.materials[1].cutout, 1);
  EXPECT_EQ(into.materials[1].pigment.image, 1);
  EXPECT_EQ(into.meshes[0].colors, m.colors);
  ASSERT_EQ(into.meshes[0].texcoords.size(), m.texcoords.size());
  EXPECT_EQ(into.meshes[0].texcoords[0].v, 0.75f);
  into.Validate();
}

TEST(Transform, AppendSceneMirrorFlipsWinding) {
  Scene into;
  Scene from = SmallScene();
  from.spheres.clear();
  from.cones.clear();
  AppendScene(into, from, Transform::Scale(Vec3f(1, 1, -1)));
  EXPECT_EQ(into.meshes[0].indices, (std::vector<uint32_t>{0, 2, 1}));
  ExpectNear(into.meshes[0].normals[0], {0, 0, -1});
}

TEST(Transform, AppendSceneRejectsEllipticalSpheresAndBadMatrices) {
  Scene into;
  const Scene from = SmallScene();
  EXPECT_THROW(AppendScene(into, from, Transform::Scale(Vec3f(1, 2, 1))), InputError);
  EXPECT_THROW(AppendScene(into, from, Transform::Scale(0)), InputError);
  Transform nan = Transform::Identity();
  nan.m[0][0] = std::nan("");
  EXPECT_THROW(AppendScene(into, from, nan), InputError);
  Transform projective = Transform::Identity();
  projective.m[3][2] = 1;
  EXPECT_THROW(AppendScene(into, from, projective), InputError);
  // Meshes alone may be scaled non-uniformly.
  Scene meshes_only = SmallScene();
  meshes_only.spheres.clear();
  meshes_only.cones.clear();
  EXPECT_NO_THROW(AppendScene(into, meshes_only, Transform::Scale(Vec3f(1, 2, 1))));
}

}  // namespace
}  // namespace rowtrace
