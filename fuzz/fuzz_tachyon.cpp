// libFuzzer harness: the input is a Tachyon .dat scene, which may INCLUDE inc.dat and
// name the image img.ppm (both in the file map; nothing is read from disk). Any
// InputError is a correct answer; every other exception, crash, leak or sanitizer report
// is a bug.
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>

#include "core/error.h"
#include "scene/load_scene.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace rowtrace;
  const std::string input(reinterpret_cast<const char*>(data), size);
  SceneFiles files({{"fuzz.dat", input},
                    {"inc.dat",
                     "SPHERE CENTER 0 0 0 RAD 1 TEXTURE AMBIENT 0.1 DIFFUSE 0.8 "
                     "SPECULAR 0 OPACITY 1 COLOR 1 0 0 TEXFUNC 0\n"},
                    {"img.ppm", std::string("P6\n2 2\n255\n") + std::string(12, '\x80')}});
  try {
    const Scene scene = LoadTachyonScene("fuzz.dat", files);
    scene.Validate();
  } catch (const InputError&) {
  }
  return 0;
}
