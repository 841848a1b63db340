// libFuzzer harness: the input is a Tachyon .dat scene, which may INCLUDE inc.dat and
// name the image img.ppm (both in the file map; nothing is read from disk). Any
// InputError is a correct answer; every other exception, crash, leak or sanitizer report
// is a bug, and so is a scene or an error that reading ahead in chunks changes.
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>

#include "core/error.h"
#include "scene/load_scene.h"

namespace {

// The scene's objects in brief, or its error: what the read-ahead must not change.
std::string Outcome(const rowtrace::Scene& scene) {
  std::string out =
      std::to_string(scene.spheres.size()) + " " + std::to_string(scene.cones.size()) + " " +
      std::to_string(scene.materials.size()) + " " + std::to_string(scene.meshes.size());
  for (const rowtrace::Sphere& s : scene.spheres)
    out += " " + std::to_string(s.center.x) + "/" + std::to_string(s.material);
  for (const rowtrace::Cone& c : scene.cones)
    out += " " + std::to_string(c.apex.y) + "/" + std::to_string(c.material);
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace rowtrace;
  const std::string input(reinterpret_cast<const char*>(data), size);
  // Read whole, and read ahead in chunks of 48 bytes (threads and all): the same scene or
  // the same error.
  std::string outcome[2];
  for (int chunked = 0; chunked < 2; ++chunked) {
    SceneFiles files({{"fuzz.dat", input},
                      {"inc.dat",
                       "SPHERE CENTER 0 0 0 RAD 1 TEXTURE AMBIENT 0.1 DIFFUSE 0.8 "
                       "SPECULAR 0 OPACITY 1 COLOR 1 0 0 TEXFUNC 0\n"},
                      {"img.ppm", std::string("P6\n2 2\n255\n") + std::string(12, '\x80')}});
    try {
      const Scene scene = LoadTachyonScene("fuzz.dat", files, chunked ? 48 : size_t{1} << 40);
      scene.Validate();
      outcome[chunked] = Outcome(scene);
    } catch (const InputError& e) {
      outcome[chunked] = e.what();
    }
  }
  if (outcome[0] != outcome[1]) __builtin_trap();
  return 0;
}
