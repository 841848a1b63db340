#include "scene/load_scene.h"

#include <algorithm>
#include <filesystem>

#include "core/error.h"
#include "scene/builtin_scenes.h"

namespace rowtrace {

Scene LoadScene(const std::string& spec, SceneFiles& files) {
  if (auto builtin = MakeBuiltinScene(spec)) {
    builtin->Validate();
    return std::move(*builtin);
  }
  std::string ext = std::filesystem::path(spec).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  Scene scene;
  if (ext == ".json") {
    scene = LoadJsonScene(spec, files);
  } else if (ext == ".nff") {
    scene = LoadNffScene(spec, files);
  } else if (ext == ".obj") {
    scene = LoadObjScene(spec, files);
  } else {
    std::error_code ec;
    if (ext.empty() && !std::filesystem::exists(spec, ec))
      throw UsageError("unknown scene '" + spec + "' (`rowtrace scenes` lists the built-ins)");
    throw UsageError(spec + ": unknown scene format '" + ext + "' (known: .json .nff .obj)");
  }
  scene.Validate();
  return scene;
}

}  // namespace rowtrace
