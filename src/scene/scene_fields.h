// The scene's fields, described once. Fields(v, x) calls v.Field(name, member) for every
// member of a scene struct, in order; the visitor recurses into nested structs and vectors
// itself. The scene's wire (scene_wire.cpp), its hash (cluster/scene_hash.cpp) and the check
// of every number's finiteness (Scene::Validate) all walk this one list, so a field listed
// here travels, is hashed and is checked alike. A field added to a struct and not here fails
// the size checks below (and SceneFields.EveryFieldTravelsAndIsHashed).
#pragma once

#include <optional>
#include <type_traits>
#include <vector>

#include "scene/scene.h"

namespace rowtrace {

template <typename T>
struct IsVector : std::false_type {};
template <typename T>
struct IsVector<std::vector<T>> : std::true_type {};
template <typename T>
struct IsOptional : std::false_type {};
template <typename T>
struct IsOptional<std::optional<T>> : std::true_type {};

// S is T or const T: one description serves visitors that read and that write.
template <typename S, typename T>
concept SceneStruct = std::is_same_v<std::remove_const_t<S>, T>;

template <typename V, SceneStruct<Camera> S>
void Fields(V& v, S& c) {
  v.Field("eye", c.eye);
  v.Field("look_at", c.look_at);
  v.Field("up", c.up);
  v.Field("fov", c.fov_degrees);
  v.Field("fov_between_pixel_centres", c.fov_between_pixel_centres);
  v.Field("left_handed", c.left_handed);
}

template <typename V, SceneStruct<Light> S>
void Fields(V& v, S& l) {
  v.Field("position", l.position);
  v.Field("color", l.color);
}

template <typename V, SceneStruct<Pigment> S>
void Fields(V& v, S& p) {
  v.Field("color", p.color);
  v.Field("checker_other", p.checker_other);
  v.Field("cell", p.cell);
  v.Field("image", p.image);
  v.Field("image_from_world", p.image_from_world);
}

template <typename V, SceneStruct<Material> S>
void Fields(V& v, S& m) {
  v.Field("name", m.name);
  v.Field("pigment", m.pigment);
  v.Field("ambient", m.ambient);
  v.Field("diffuse", m.diffuse);
  v.Field("specular", m.specular);
  v.Field("shininess", m.shininess);
  v.Field("reflection", m.reflection);
  v.Field("transmission", m.transmission);
  v.Field("ior", m.ior);
  v.Field("fresnel", m.fresnel);
  v.Field("texture", m.texture);
  v.Field("cutout", m.cutout);
}

template <typename V, SceneStruct<Sphere> S>
void Fields(V& v, S& s) {
  v.Field("center", s.center);
  v.Field("radius", s.radius);
  v.Field("material", s.material);
  v.Field("inside_only", s.inside_only);
}

template <typename V, SceneStruct<Cone> S>
void Fields(V& v, S& c) {
  v.Field("base", c.base);
  v.Field("base_radius", c.base_radius);
  v.Field("apex", c.apex);
  v.Field("apex_radius", c.apex_radius);
  v.Field("material", c.material);
  v.Field("inside_only", c.inside_only);
}

template <typename V, SceneStruct<TexCoord> S>
void Fields(V& v, S& t) {
  v.Field("u", t.u);
  v.Field("v", t.v);
}

template <typename V, SceneStruct<TriangleMesh> S>
void Fields(V& v, S& m) {
  v.Field("name", m.name);
  v.Field("positions", m.positions);
  v.Field("normals", m.normals);
  v.Field("indices", m.indices);
  v.Field("material", m.material);
  v.Field("face_materials", m.face_materials);
  v.Field("colors", m.colors);
  v.Field("texcoords", m.texcoords);
}

template <typename V, SceneStruct<Texture> S>
void Fields(V& v, S& t) {
  v.Field("name", t.name);
  v.Field("width", t.width);
  v.Field("height", t.height);
  v.Field("rgba", t.rgba);
  v.Field("grey_alpha", t.grey_alpha);
}

template <typename V, SceneStruct<Scene> S>
void Fields(V& v, S& s) {
  v.Field("name", s.name);
  v.Field("camera", s.camera);
  v.Field("background", s.background);
  v.Field("ambient", s.ambient);
  v.Field("lights", s.lights);
  v.Field("materials", s.materials);
  v.Field("spheres", s.spheres);
  v.Field("cones", s.cones);
  v.Field("meshes", s.meshes);
  v.Field("width", s.width);
  v.Field("height", s.height);
  v.Field("max_depth", s.max_depth);
  v.Field("textures", s.textures);
}

// Whether Fields describes T (the visitors recurse into it).
struct FieldProbe {
  template <typename T>
  void Field(const char*, T&) {}
};
template <typename T>
concept HasFields = requires(FieldProbe& probe, T& t) {
  Fields(probe, t);
};

// The structs that travel as bytes, and their sizes when Fields above was written: a field
// added to one must be added to its Fields too, and the size here then.
static_assert(sizeof(Camera) == 44, "a field of Camera is missing from Fields(Camera)");
static_assert(sizeof(Light) == 24, "a field of Light is missing from Fields");
static_assert(sizeof(Sphere) == 24, "a field of Sphere is missing from Fields(Sphere)");
static_assert(sizeof(Cone) == 40, "a field of Cone is missing from Fields(Cone)");

}  // namespace rowtrace
