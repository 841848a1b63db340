#include "core/error.h"
#include "scene/load_scene.h"

namespace rowtrace {

Scene LoadJsonScene(const std::string& path, SceneFiles& files) {
  files.Read(path);
  throw InputError(path + ": JSON scenes are not read yet");
}

}  // namespace rowtrace
