// The scene model: what is in the world, independent of how it is loaded or rendered.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/color.h"
#include "core/enum_names.h"
#include "core/ray.h"  // MaterialId
#include "core/vec.h"
#include "scene/texture.h"

namespace rowtrace {

// How a camera maps the film to rays. kPinhole is rowtrace's own: a vertical field of view,
// pixels sampled at their centres. The others are Tachyon's, over an image plane at
// distance 1 along the view whose window [left, right] x [bottom, top] the image fills,
// sampled at whole pixel positions from the lower left as Tachyon samples it: perspective
// (with a lens for depth of field when `aperture` > 0), orthographic (the window in world
// units), and fisheye (the window in radians of longitude and latitude). The window is
// `window` when `frustum` is set (Tachyon's FRUSTUM), else 1 / zoom high and as wide as the
// image's proportions divided by `aspect` make it.
enum class Projection : uint8_t { kPinhole, kPerspective, kOrthographic, kFisheye };

template <>
struct EnumNames<Projection> {
  static constexpr std::pair<Projection, std::string_view> kTable[] = {
      {Projection::kPinhole, "pinhole"},
      {Projection::kPerspective, "perspective"},
      {Projection::kOrthographic, "orthographic"},
      {Projection::kFisheye, "fisheye"}};
};

struct Camera {
  Vec3f eye{0, 0, 0};
  Vec3f look_at{0, 0, 1};
  Vec3f up{0, 1, 0};
  float fov_degrees = 45;  // vertical field of view
  // How the angle is measured: between the outer edges of the image (the usual pinhole
  // convention), or between the centres of the first and last pixel rows (NFF's).
  bool fov_between_pixel_centres = false;
  // Left-handed (POV-Ray's frame: +x right, +y up, looking down +z) or right-handed.
  bool left_handed = true;
  Projection projection = Projection::kPinhole;
  float zoom = 1, aspect = 1;
  bool frustum = false;
  std::array<float, 4> window{-0.5f, 0.5f, -0.5f, 0.5f};  // left, right, bottom, top
  // Depth of field, in focus on the plane `focal_distance` along the view. kPinhole: a round
  // lens `aperture` across, in scene units. kPerspective: a square lens of this size,
  // relative to the window, which stays at distance 1. (Tachyon 0.99b6 reads FOCALLENGTH and
  // then focuses at 1 whatever it says; rowtrace honours it, as later Tachyons do VMD's
  // FOCALDIST.)
  float aperture = 0;
  float focal_distance = 1;
};

// kSphere and kQuad are area lights, which Whitted's shading samples (`samples` shadow rays
// to points of the light, for soft shadows); Tachyon's shading lights them as points.
enum class LightKind : uint8_t { kPoint, kSpot, kDirectional, kSphere, kQuad };
template <>
struct EnumNames<LightKind> {
  static constexpr std::pair<LightKind, std::string_view> kTable[] = {
      {LightKind::kPoint, "point"},
      {LightKind::kSpot, "spot"},
      {LightKind::kDirectional, "directional"},
      {LightKind::kSphere, "sphere"},
      {LightKind::kQuad, "quad"}};
};

struct Light {
  Vec3f position;
  RGB color{1, 1, 1};  // Whitted's lights do not fall off with distance
  // Tachyon's kinds (its shading alone reads these): a spot lights a cone about `direction`,
  // fully within `spot_inner` radians of it, fading linearly to nothing at `spot_outer`; a
  // directional light sends its light along `direction` from infinitely far. Point and spot
  // lights fall off as 1 / (c + l d + q d^2) for `attenuation` (c, l, q) at distance d.
  LightKind kind = LightKind::kPoint;
  Vec3f direction{0, 0, 1};
  float spot_inner = 0, spot_outer = 0;
  std::array<float, 3> attenuation{1, 0, 0};
  // Area lights, of the same total light as a point at `position`: kSphere, a ball of
  // `radius` about it, sampled as the disc it shows each point it lights (POV-Ray's
  // circular, oriented area_light); kQuad, the parallelogram position + s edge1 + t edge2
  // for s, t in [-1/2, 1/2].
  float radius = 0;
  Vec3f edge1{0, 0, 0}, edge2{0, 0, 0};
  int32_t samples = 1;  // shadow rays a shaded point sends to an area light
  static constexpr int kMaxSamples = 4096;
  bool Area() const { return kind == LightKind::kSphere || kind == LightKind::kQuad; }
};

// Ambient occlusion as Tachyon has it (its SHADER_MODE's AMBIENT_OCCLUSION, for Whitted's
// shading): a sky of `color` lights each diffuse surface from the hemisphere its normal
// faces, as far as `samples` cosine-distributed rays, each `distance` long, find it open; the
// other lights' share is scaled by `direct_scale` (RESCALE_DIRECT). Off at 0 samples.
struct AmbientOcclusion {
  int32_t samples = 0;
  float distance = 1e30f;
  RGB color{1, 1, 1};
  float direct_scale = 1;
  static constexpr int kMaxSamples = 4096;
};

// A texture coordinate: OBJ's `vt`, (0, 0) the image's lower left corner.
struct TexCoord {
  float u = 0, v = 0;
};

// A solid colour, or a 3D checker of two colours with cubic cells of side `cell`.
struct Pigment {
  RGB color{1, 1, 1};
  std::optional<RGB> checker_other;
  float cell = 1;

  // Which of the two colours lies at `pos`: 0 for `color`, 1 for `checker_other`.
  int CellAt(const Vec3f& pos) const;
  // CellAt, and in `key` which cell of the checker `pos` lies in, hashed (0 for a solid colour).
  int CellAt(const Vec3f& pos, uint64_t* key) const;
  RGB ColorAt(const Vec3f& pos) const { return CellAt(pos) == 0 ? color : *checker_other; }

  // An image (an index into Scene::textures, -1 for none) in place of `color`, projected
  // along z: the point p takes the texel at (u, v) = (a . p + a[3], b . p + b[3]) for the
  // rows a and b of `image_from_world`, the inverse of the transform that places the
  // image's unit square [0, 1]^2 of the x-y plane in the scene.
  int32_t image = -1;
  std::array<float, 8> image_from_world{1, 0, 0, 0, 0, 1, 0, 0};
  TexCoord ImageCoordAt(const Vec3f& p) const {
    const auto& m = image_from_world;
    return TexCoord{m[0] * p.x + m[1] * p.y + m[2] * p.z + m[3],
                    m[4] * p.x + m[5] * p.y + m[6] * p.z + m[7]};
  }
};

// Whitted's shading model with POV-Ray's names:
//   ambient * scene ambient * colour
//   + sum over visible lights of light * (diffuse * colour * N.L + specular * (R.L)^shininess)
//   + reflection * reflected ray + transmission * refracted ray.
// With `fresnel`, the reflected weight is max(reflection, F) and the transmitted weight
// (1 - that) * transmission, F being the dielectric Fresnel reflectance for `ior`.
// Tachyon's procedural and image textures (TEXFUNC 1-10), which colour a surface by where it
// is hit. Image ones (7-10) read Scene::textures[image].
enum class TextureFunction : uint8_t {
  kConstant,
  kChecker,
  kGrit,
  kMarble,
  kWood,
  kGradient,
  kCylinderChecker,
  kCylinderImage,
  kSphereImage,
  kPlaneImage,
  kVolumeImage,
};

template <>
struct EnumNames<TextureFunction> {
  static constexpr std::pair<TextureFunction, std::string_view> kTable[] = {
      {TextureFunction::kConstant, "constant"},
      {TextureFunction::kChecker, "checker"},
      {TextureFunction::kGrit, "grit"},
      {TextureFunction::kMarble, "marble"},
      {TextureFunction::kWood, "wood"},
      {TextureFunction::kGradient, "gradient"},
      {TextureFunction::kCylinderChecker, "cylinder checker"},
      {TextureFunction::kCylinderImage, "cylinder image"},
      {TextureFunction::kSphereImage, "sphere image"},
      {TextureFunction::kPlaneImage, "plane image"},
      {TextureFunction::kVolumeImage, "volume image"}};
};

struct ProceduralTexture {
  TextureFunction function = TextureFunction::kConstant;
  Vec3f center, rotate, scale{1, 1, 1};
  Vec3f uaxis{1, 0, 0}, vaxis{0, 1, 0}, waxis{0, 0, 1};
  int32_t image = -1;
};

struct Material {
  std::string name;
  Pigment pigment;
  float ambient = 0.1f;
  float diffuse = 0.7f;
  float specular = 0;   // Phong highlight weight
  float shininess = 1;  // Phong exponent
  RGB reflection{0, 0, 0};
  RGB transmission{0, 0, 0};
  float ior = 1;
  bool fresnel = false;
  // Indices into Scene::textures, -1 for none: an image multiplying the colour (OBJ's
  // map_Kd), and one whose opacity cuts the surface out (map_d), on meshes with texture
  // coordinates.
  int32_t texture = -1;
  int32_t cutout = -1;
  // Tachyon's shading reads ambient, diffuse, reflection (its SPECULAR: a grey mirror),
  // transmission (1 - its OPACITY, straight through), specular and shininess (its PHONG and
  // PHONG_SIZE: a Blinn highlight), and these.
  bool phong_metal = false;  // the highlight takes the surface's colour, not the light's
  bool raster3d = false;     // TRANSMODE R3D: opaquer where the surface is seen edge-on
  float outline = 0, outline_width = 0;  // darkens silhouettes by `outline`
  bool emissive = false;  // a light's visible ball: its colour, unshaded, casting no shadow
  ProceduralTexture procedural;

  bool Transmissive() const { return !transmission.IsBlack(); }

  // The weights of the mirror and refracted rays leaving a hit of unit direction `dir`
  // on a surface of shading normal `n` (facing against `dir`), entered from outside when
  // `entering`: Fresnel's split where asked for, total internal reflection folded into the
  // mirror. `transmit` is black when no refracted ray leaves.
  struct SpecularWeights {
    RGB reflect, transmit;
    Vec3f refracted_dir;
  };
  SpecularWeights SpecularAt(const Vec3f& dir, const Vec3f& n, bool entering) const;
};

struct Sphere {
  Vec3f center;
  float radius = 1;
  MaterialId material = 0;
  bool inside_only = false;  // only the inner surface is visible (NFF's negative radius)
};

// A flat ring (Tachyon's RING), or a disc where `inner` is 0; Tachyon's PLANE is a disc too
// wide to show an edge (kFarDisc). The normal is of unit length.
struct Disc {
  Vec3f center;
  Vec3f normal{0, 1, 0};
  float inner = 0, outer = 1;
  MaterialId material = 0;
};
constexpr float kFarDisc = 1e11f;

// An axis-aligned box (Tachyon's BOX), seen from inside as from outside.
struct Box {
  Vec3f min, max;
  MaterialId material = 0;
};

// Tachyon's clip groups: the objects from `first_object` up to `end_object` (object
// numbers, see Scene) keep only the points p with Dot(normal, p) <= offset for each of
// their planes, clip_planes[first_plane] on for `plane_count`: a ray meets what is left,
// and passes where a plane cut the object away.
struct ClipPlane {
  Vec3f normal;
  float offset = 0;
};
struct ClipRange {
  uint32_t first_object = 0, end_object = 0;
  uint32_t first_plane = 0, plane_count = 0;
};

// An open cylinder or truncated cone between two centres (NFF's `c`): no end caps.
struct Cone {
  Vec3f base;
  float base_radius = 1;
  Vec3f apex;
  float apex_radius = 1;
  MaterialId material = 0;
  bool inside_only = false;
};

// Triangles sharing vertices. `normals`, when present, has one normal per vertex and the
// surface is shaded smoothly; `face_materials`, when present, has one entry per triangle.
// `colors` (a diffuse colour per vertex, replacing the pigment's) and `texcoords`, when
// present, have one entry per vertex and are interpolated across each triangle.
struct TriangleMesh {
  std::string name;
  std::vector<Vec3f> positions;
  std::vector<Vec3f> normals;
  std::vector<uint32_t> indices;  // 3 per triangle
  MaterialId material = 0;
  std::vector<MaterialId> face_materials;
  std::vector<RGB> colors;
  std::vector<TexCoord> texcoords;

  size_t TriangleCount() const { return indices.size() / 3; }
  MaterialId MaterialOf(size_t triangle) const {
    return face_materials.empty() ? material : face_materials[triangle];
  }
};

// Coordinates rowtrace renders correctly lie within +-kMaxCoordinate: past about 7e12 a
// triangle test's products (an edge cubed) overflow a float, in Embree as in the flat path.
// Vertices, centres, radii, lights and the camera are held to it.
constexpr float kMaxCoordinate = 1e12f;
inline bool WithinCoordinateRange(const Vec3f& v) {
  return std::abs(v.x) <= kMaxCoordinate && std::abs(v.y) <= kMaxCoordinate &&
         std::abs(v.z) <= kMaxCoordinate;  // false for NaN
}
// A ball (a sphere, or a cone's end disc) of `radius` about `c` stays within range.
inline bool BallWithinRange(const Vec3f& c, float radius) {
  const float room = kMaxCoordinate - radius;
  return radius <= kMaxCoordinate && std::abs(c.x) <= room && std::abs(c.y) <= room &&
         std::abs(c.z) <= room;
}
// A cone flatter than this (height over its larger radius) cannot be intersected in double
// without its quadratic's terms (the slope squared) drowning the answer: at 1e-8 a disc's
// image fell apart, at 1e-6 it matched 1e-2's.
constexpr float kFlattestCone = 1e-6f;
// Empty, or why cone `c` is too flat: "its height, 1e-30, is under a millionth of its radius,
// 100000".
std::string ConeTooFlat(const Vec3f& base, const Vec3f& apex, float base_radius, float apex_radius);
// How messages end: "sphere 3 reaches" kBeyondRange.
constexpr char kBeyondRange[] = " beyond +-1e12 (the range of coordinates rowtrace renders)";

// How a scene's surfaces are shaded: rowtrace's own model (Whitted's with POV-Ray's names,
// Material above) for JSON, NFF and OBJ scenes, or Tachyon's for its .dat scenes, which
// must look as Tachyon draws them (docs/scene-format.md, "Tachyon").
enum class ShadingModel : uint8_t { kWhitted, kTachyon };

enum class TachyonShader : uint8_t { kFull, kMedium, kLow, kLowest };
enum class FogKind : uint8_t { kNone, kLinear, kExp, kExp2 };
enum class SkyKind : uint8_t { kSolid, kSphere, kOrthoPlane };
template <>
struct EnumNames<ShadingModel> {
  static constexpr std::pair<ShadingModel, std::string_view> kTable[] = {
      {ShadingModel::kWhitted, "whitted"}, {ShadingModel::kTachyon, "tachyon"}};
};
template <>
struct EnumNames<TachyonShader> {
  static constexpr std::pair<TachyonShader, std::string_view> kTable[] = {
      {TachyonShader::kFull, "full"},
      {TachyonShader::kMedium, "medium"},
      {TachyonShader::kLow, "low"},
      {TachyonShader::kLowest, "lowest"}};
};
template <>
struct EnumNames<FogKind> {
  static constexpr std::pair<FogKind, std::string_view> kTable[] = {{FogKind::kNone, "none"},
                                                                    {FogKind::kLinear, "linear"},
                                                                    {FogKind::kExp, "exp"},
                                                                    {FogKind::kExp2, "exp2"}};
};
template <>
struct EnumNames<SkyKind> {
  static constexpr std::pair<SkyKind, std::string_view> kTable[] = {
      {SkyKind::kSolid, "solid"},
      {SkyKind::kSphere, "sky sphere"},
      {SkyKind::kOrthoPlane, "sky ortho plane"}};
};

// The scene-wide settings of Tachyon's shading (its SHADER_MODE, FOG, BACKGROUND_GRADIENT).
struct TachyonLook {
  TachyonShader shader = TachyonShader::kFull;
  bool trans_vmd = false;       // transparency blends (VMD's); else it adds to the surface
  bool trans_raster3d = false;  // every surface opaquer where seen edge-on
  bool shadow_filter = true;    // transparent surfaces dim shadows; else they cast none
  bool fog_vmd = false;         // primary rays fog by their depth along the view
  int32_t trans_max_surfaces = 2147483646;
  FogKind fog = FogKind::kNone;
  float fog_start = 0, fog_end = 1, fog_density = 1;
  RGB fog_color{0, 0, 0};
  SkyKind sky = SkyKind::kSolid;  // kSolid: Scene::background
  Vec3f sky_up{0, 1, 0};
  float sky_top = 0.3f, sky_bottom = 0;
  RGB sky_top_color{0, 0, 0}, sky_bottom_color{0, 0, 0.5f};
  int32_t ao_samples = 0;  // ambient occlusion, off at 0
  RGB ao_color{1, 1, 1};
  float light_scale = 1;  // RESCALE_DIRECT: every light's share times this
};

// A box about disc `d`.
Bounds3f DiscBounds(const Disc& d);

struct Scene;
// What first lies beyond kMaxCoordinate among the scene's spheres, cones and meshes from the
// given indices on ("sphere 3", "a vertex of mesh 'tree'"); empty if nothing does.
std::string FirstOutOfRange(const Scene& scene, size_t sphere_begin, size_t cone_begin,
                            size_t mesh_begin);

struct Scene {
  std::string name;
  Camera camera;
  RGB background{0, 0, 0};
  RGB ambient{1, 1, 1};  // multiplied by each material's `ambient`
  std::vector<Light> lights;
  AmbientOcclusion occlusion;  // ShadingModel::kWhitted
  std::vector<Material> materials;
  std::vector<Sphere> spheres;
  std::vector<Cone> cones;
  std::vector<TriangleMesh> meshes;
  std::vector<Disc> discs;
  std::vector<Box> boxes;
  ShadingModel shading = ShadingModel::kWhitted;
  TachyonLook look;  // ShadingModel::kTachyon
  // Defaults the command line may override.
  int width = 600;
  int height = 600;
  int max_depth = 5;  // the primary ray counts as depth 1
  // Samples a pixel the scene asks for when --aa is not given (Tachyon's ANTIALIASING, plus
  // its first sample); 0 for none.
  int samples = 0;
  std::vector<Texture> textures;  // Material::texture and ::cutout index them
  // Clip groups: ranges in increasing object order, none overlapping.
  std::vector<ClipPlane> clip_planes;
  std::vector<ClipRange> clip_ranges;

  MaterialId AddMaterial(Material m) {
    materials.push_back(std::move(m));
    return static_cast<MaterialId>(materials.size() - 1);
  }
  size_t TriangleCount() const;
  Bounds3f Bounds() const;

  // Object numbers (Hit::object, what the interpolation's similarity test compares):
  // spheres first, then cones, then one number per mesh, then discs and boxes.
  uint32_t FirstConeObject() const { return static_cast<uint32_t>(spheres.size()); }
  uint32_t FirstMeshObject() const {
    return FirstConeObject() + static_cast<uint32_t>(cones.size());
  }
  uint32_t FirstDiscObject() const {
    return FirstMeshObject() + static_cast<uint32_t>(meshes.size());
  }
  uint32_t FirstBoxObject() const {
    return FirstDiscObject() + static_cast<uint32_t>(discs.size());
  }
  uint32_t ObjectCount() const { return FirstBoxObject() + static_cast<uint32_t>(boxes.size()); }

  // The clip range object `object` lies in, or null.
  const ClipRange* ClipOf(uint32_t object) const;
  // Whether point `p` is cut away by clip range `r`'s planes.
  bool ClippedAway(const ClipRange& r, const Vec3f& p) const {
    for (uint32_t k = r.first_plane; k < r.first_plane + r.plane_count; ++k)
      if (Dot(clip_planes[k].normal, p) > clip_planes[k].offset) return true;
    return false;
  }

  // Throws InputError naming the first inconsistency (a material id out of range, an index
  // past the vertex array, a coordinate beyond kMaxCoordinate, a non-positive radius, lights
  // too bright to add up...).
  void Validate() const;

  // What a surface may send back, at most, under all of the scene's lights at once.
  static constexpr double kBrightestSurface = 1e18;

 private:
  void CheckBrightness() const;

 public:
};

// The texture coordinate where a ray crosses the plane of triangle `triangle` of a mesh
// that has texture coordinates. Computed from the ray and the triangle alone (in double, in
// one place), not from an intersector's barycentrics, so that both intersectors and the
// shading see the same texel to the bit.
TexCoord TexCoordOnRay(const TriangleMesh& mesh, uint32_t triangle, const Vec3f& org,
                       const Vec3f& dir);

// Whether a ray's hit on a mesh triangle is cut away by its material's cut-out (the
// texture's opacity there is below kCutOutOpacity): both intersectors ask, for closest
// hits and shadow rays alike.
bool CutAway(const Scene& scene, const TriangleMesh& mesh, uint32_t triangle, const Vec3f& org,
             const Vec3f& dir);

}  // namespace rowtrace
