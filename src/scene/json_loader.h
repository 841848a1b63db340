// The JSON scene format (docs/scene-format.md). LoadJsonScene itself is declared in
// scene/load_scene.h; this header adds what tests and documentation need to see.
#pragma once

#include <set>
#include <string>
#include <vector>

#include "scene/animation.h"
#include "scene/scene.h"
#include "scene/scene_files.h"

namespace rowtrace {

// One kind of JSON object in a scene file and the keys it may hold. "comment" is allowed
// in every kind and is not listed.
struct JsonObjectKeys {
  std::string kind;  // "scene", "camera", "sphere", ...
  std::vector<std::string> keys;
};
const std::vector<JsonObjectKeys>& JsonSceneKeys();

// LoadJsonScene that also records every "kind.key" it read (comments as "*.comment").
Scene LoadJsonScene(const std::string& path, SceneFiles& files, std::set<std::string>* keys_used);
// The same, also reading the scene's animation into `animation` (frames 0 for a still scene).
Scene LoadJsonScene(const std::string& path, SceneFiles& files, std::set<std::string>* keys_used,
                    Animation* animation);

}  // namespace rowtrace
