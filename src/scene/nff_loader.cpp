#include "core/error.h"
#include "scene/load_scene.h"

namespace rowtrace {

Scene LoadNffScene(const std::string& path, SceneFiles& files) {
  files.Read(path);
  throw InputError(path + ": NFF scenes are not read yet");
}

}  // namespace rowtrace
