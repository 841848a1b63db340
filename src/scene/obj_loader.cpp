#include "core/error.h"
#include "scene/load_scene.h"

namespace rowtrace {

Scene LoadObjScene(const std::string& path, SceneFiles& files) {
  files.Read(path);
  throw InputError(path + ": OBJ scenes are not read yet");
}

}  // namespace rowtrace
