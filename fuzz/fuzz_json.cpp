// libFuzzer harness: the input is a JSON scene, which may include the small NFF, OBJ and
// MTL files served beside it.
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>

#include "core/error.h"
#include "scene/load_scene.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace rowtrace;
  SceneFiles files({
      {"fuzz.json", std::string(reinterpret_cast<const char*>(data), size)},
      {"part.nff", "f 1 0 0 1 0 1 0 1\ns 0 0 0 1\np 3 0 0 0 1 0 0 0 1 0\nl 0 5 0\n"},
      {"part.obj", "mtllib part.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl m\nf 1 2 3\n"},
      {"part.mtl", "newmtl m\nKd 1 0 0\n"},
  });
  try {
    const Scene scene = LoadJsonScene("fuzz.json", files);
    scene.Validate();
  } catch (const InputError&) {
  }
  return 0;
}
