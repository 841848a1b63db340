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
  v.Field("projection", c.projection);
  v.Field("zoom", c.zoom);
  v.Field("aspect", c.aspect);
  v.Field("frustum", c.frustum);
  v.Field("window", c.window);
  v.Field("aperture", c.aperture);
  v.Field("focal_distance", c.focal_distance);
}

template <typename V, SceneStruct<Light> S>
void Fields(V& v, S& l) {
  v.Field("position", l.position);
  v.Field("color", l.color);
  v.Field("kind", l.kind);
  v.Field("direction", l.direction);
  v.Field("spot_inner", l.spot_inner);
  v.Field("spot_outer", l.spot_outer);
  v.Field("attenuation", l.attenuation);
  v.Field("radius", l.radius);
  v.Field("edge1", l.edge1);
  v.Field("edge2", l.edge2);
  v.Field("samples", l.samples);
}

template <typename V, SceneStruct<AmbientOcclusion> S>
void Fields(V& v, S& o) {
  v.Field("samples", o.samples);
  v.Field("distance", o.distance);
  v.Field("color", o.color);
  v.Field("direct_scale", o.direct_scale);
}

template <typename V, SceneStruct<Pigment> S>
void Fields(V& v, S& p) {
  v.Field("color", p.color);
  v.Field("checker_other", p.checker_other);
  v.Field("cell", p.cell);
  v.Field("image", p.image);
  v.Field("image_from_world", p.image_from_world);
}

template <typename V, SceneStruct<ProceduralTexture> S>
void Fields(V& v, S& t) {
  v.Field("function", t.function);
  v.Field("center", t.center);
  v.Field("rotate", t.rotate);
  v.Field("scale", t.scale);
  v.Field("uaxis", t.uaxis);
  v.Field("vaxis", t.vaxis);
  v.Field("waxis", t.waxis);
  v.Field("image", t.image);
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
  v.Field("phong_metal", m.phong_metal);
  v.Field("raster3d", m.raster3d);
  v.Field("outline", m.outline);
  v.Field("outline_width", m.outline_width);
  v.Field("emissive", m.emissive);
  v.Field("procedural", m.procedural);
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

template <typename V, SceneStruct<Disc> S>
void Fields(V& v, S& d) {
  v.Field("center", d.center);
  v.Field("normal", d.normal);
  v.Field("inner", d.inner);
  v.Field("outer", d.outer);
  v.Field("material", d.material);
}

template <typename V, SceneStruct<ClipPlane> S>
void Fields(V& v, S& p) {
  v.Field("normal", p.normal);
  v.Field("offset", p.offset);
}

template <typename V, SceneStruct<ClipRange> S>
void Fields(V& v, S& r) {
  v.Field("first_object", r.first_object);
  v.Field("end_object", r.end_object);
  v.Field("first_plane", r.first_plane);
  v.Field("plane_count", r.plane_count);
}

template <typename V, SceneStruct<Box> S>
void Fields(V& v, S& b) {
  v.Field("min", b.min);
  v.Field("max", b.max);
  v.Field("material", b.material);
}

template <typename V, SceneStruct<TachyonLook> S>
void Fields(V& v, S& l) {
  v.Field("shader", l.shader);
  v.Field("trans_vmd", l.trans_vmd);
  v.Field("trans_raster3d", l.trans_raster3d);
  v.Field("shadow_filter", l.shadow_filter);
  v.Field("fog_vmd", l.fog_vmd);
  v.Field("trans_max_surfaces", l.trans_max_surfaces);
  v.Field("fog", l.fog);
  v.Field("fog_start", l.fog_start);
  v.Field("fog_end", l.fog_end);
  v.Field("fog_density", l.fog_density);
  v.Field("fog_color", l.fog_color);
  v.Field("sky", l.sky);
  v.Field("sky_up", l.sky_up);
  v.Field("sky_top", l.sky_top);
  v.Field("sky_bottom", l.sky_bottom);
  v.Field("sky_top_color", l.sky_top_color);
  v.Field("sky_bottom_color", l.sky_bottom_color);
  v.Field("ao_samples", l.ao_samples);
  v.Field("ao_color", l.ao_color);
  v.Field("light_scale", l.light_scale);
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
  v.Field("depth", t.depth);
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
  v.Field("occlusion", s.occlusion);
  v.Field("materials", s.materials);
  v.Field("spheres", s.spheres);
  v.Field("cones", s.cones);
  v.Field("meshes", s.meshes);
  v.Field("discs", s.discs);
  v.Field("boxes", s.boxes);
  v.Field("shading", s.shading);
  v.Field("look", s.look);
  v.Field("width", s.width);
  v.Field("height", s.height);
  v.Field("max_depth", s.max_depth);
  v.Field("samples", s.samples);
  v.Field("textures", s.textures);
  v.Field("clip_planes", s.clip_planes);
  v.Field("clip_ranges", s.clip_ranges);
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
static_assert(sizeof(Camera) == 80, "a field of Camera is missing from Fields(Camera)");
static_assert(sizeof(Light) == 92, "a field of Light is missing from Fields(Light)");
static_assert(sizeof(Disc) == 36, "a field of Disc is missing from Fields(Disc)");
static_assert(sizeof(ClipPlane) == 16, "a field of ClipPlane is missing from Fields(ClipPlane)");
static_assert(sizeof(ClipRange) == 16, "a field of ClipRange is missing from Fields(ClipRange)");
static_assert(sizeof(AmbientOcclusion) == 24,
              "a field of AmbientOcclusion is missing from its Fields");
static_assert(sizeof(Box) == 28, "a field of Box is missing from Fields(Box)");
static_assert(sizeof(TachyonLook) == 108, "a field of TachyonLook is missing from its Fields");
static_assert(sizeof(ProceduralTexture) == 80, "a field is missing from Fields(ProceduralTexture)");
static_assert(sizeof(Sphere) == 24, "a field of Sphere is missing from Fields(Sphere)");
static_assert(sizeof(Cone) == 40, "a field of Cone is missing from Fields(Cone)");

}  // namespace rowtrace
