// libFuzzer harness: the input is an OBJ file, optionally followed by a line "#--mtl--"
// and the MTL file that the OBJ may name as fuzz.mtl.
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>

#include "core/error.h"
#include "scene/mesh_import.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace rowtrace;
  const std::string input(reinterpret_cast<const char*>(data), size);
  static const std::string kSplit = "\n#--mtl--\n";
  std::map<std::string, std::string> map;
  const size_t at = input.find(kSplit);
  if (at == std::string::npos) {
    map["fuzz.obj"] = input;
  } else {
    map["fuzz.obj"] = input.substr(0, at);
    map["fuzz.mtl"] = input.substr(at + kSplit.size());
  }
  SceneFiles files(std::move(map));
  std::vector<std::string> warnings;
  ImportOptions options;
  options.warnings = &warnings;
  try {
    const Scene scene = ImportObj("fuzz.obj", files, options);
    scene.Validate();
  } catch (const InputError&) {
  }
  return 0;
}
