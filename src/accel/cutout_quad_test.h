// For the tests of cut-outs through both kinds of acceleration structure: a 2x2 texture
// whose right column is cut away, material 0 cut out by it, material 1 plain, and a quad
// across (-1..1, -1..1) at z = 3 textured with it (not yet added to the scene).
#pragma once

#include "scene/scene.h"

namespace rowtrace {

inline TriangleMesh AddCutOutQuadMaterials(Scene* s) {
  Texture t;
  t.name = "cut";
  t.width = t.height = 2;
  t.rgba = {0, 0, 0, 255, 0, 0, 0, 0, 0, 0, 0, 255, 0, 0, 0, 0};  // the right column cut away
  s->textures.push_back(t);
  Material cut;
  cut.cutout = 0;
  s->AddMaterial(cut);
  s->AddMaterial(Material{});
  TriangleMesh quad;
  quad.positions = {{-1, -1, 3}, {1, -1, 3}, {1, 1, 3}, {-1, 1, 3}};
  quad.texcoords = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  quad.indices = {0, 1, 2, 0, 2, 3};
  return quad;
}

}  // namespace rowtrace
