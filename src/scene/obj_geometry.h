// The geometry of an OBJ file as read, before triangulation: what both OBJ readers (the
// plain-file fast path and tinyobjloader) hand to the mesh builder.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace rowtrace {

// The faces between two `o` or `g` statements: ranges of ObjGeometry's face and corner
// arrays.
struct ObjShape {
  std::string name;
  size_t first_face = 0, face_count = 0;
  size_t first_corner = 0, corner_count = 0;
};

struct ObjGeometry {
  std::vector<float> vertices;         // x y z per `v`
  std::vector<float> normals;          // x y z per `vn`
  std::vector<int32_t> corner_vertex;  // 0-based, per face corner
  std::vector<int32_t> corner_normal;  // 0-based or -1; empty when no corner names one
  std::vector<uint32_t> face_size;     // corners per face
  std::vector<int32_t> face_material;  // material per face, -1 for none; empty: none at all
  std::vector<ObjShape> shapes;
  std::vector<float> colors;             // r g b per `v`; empty unless every `v` has one
  std::vector<float> texcoords;          // u v per `vt`
  std::vector<int32_t> corner_texcoord;  // 0-based or -1; empty when no corner names one

  int32_t NormalOf(size_t corner) const {
    return corner < corner_normal.size() ? corner_normal[corner] : -1;
  }
  int32_t MaterialOf(size_t face) const {
    return face < face_material.size() ? face_material[face] : -1;
  }
};

// Called now and then with how many bytes of the text are parsed.
using ParseProgress = std::function<void(size_t parsed_bytes)>;

// Reads an OBJ file that uses only what big meshes use: `v` (with or without an r g b
// colour, but the same for every `v`) and `vn` with plain decimal numbers, `vt`, `f` with 3 or more
// valid corners, `o`, `g`, `s` and comments. Lines are split into chunks parsed on every CPU the
// process may run on when the text is big. Returns nothing for anything else (materials, other
// statements, any number or index out of the plain forms, a NUL byte): tinyobjloader and the checks
// that report problems with file:line read those files. Numbers are converted exactly as
// tinyobjloader does.
std::optional<ObjGeometry> ParsePlainObj(std::string_view text, const ParseProgress& progress = {},
                                         size_t chunk_bytes = 0);

}  // namespace rowtrace
