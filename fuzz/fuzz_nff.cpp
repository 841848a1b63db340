// libFuzzer harness: the input is an NFF file. Any InputError is a correct answer; every
// other exception, crash, leak or sanitizer report is a bug.
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>

#include "core/error.h"
#include "scene/mesh_import.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace rowtrace;
  SceneFiles files({{"fuzz.nff", std::string(reinterpret_cast<const char*>(data), size)}});
  std::vector<std::string> warnings;
  ImportOptions options;
  options.warnings = &warnings;
  try {
    const Scene scene = ImportNff("fuzz.nff", files, options);
    scene.Validate();
  } catch (const InputError&) {
  }
  return 0;
}
