// Turns what the user named on the command line into a Scene: a built-in name, or a file
// whose extension picks the loader (.json, .nff, .obj).
#pragma once

#include <string>

#include "scene/scene.h"
#include "scene/scene_files.h"

namespace rowtrace {

// Throws InputError (file:line:col: message) for a bad file, UsageError for an unknown
// built-in or extension. Validates the scene before returning it.
Scene LoadScene(const std::string& spec, SceneFiles& files);

// The loaders. Each reads `path` (and whatever it references) through `files`.
Scene LoadJsonScene(const std::string& path, SceneFiles& files);
Scene LoadNffScene(const std::string& path, SceneFiles& files);
Scene LoadObjScene(const std::string& path, SceneFiles& files);

}  // namespace rowtrace
