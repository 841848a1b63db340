// Turns what the user named on the command line into a Scene: a built-in name, or a file
// whose extension picks the loader (.json, .nff, .obj).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "scene/animation.h"
#include "scene/scene.h"
#include "scene/scene_files.h"

namespace rowtrace {

// Throws InputError (file:line:col: message) for a bad file, UsageError for an unknown
// built-in or extension. Validates the scene before returning it. A bare name that is
// neither a built-in nor a file is looked up among the shipped scenes.
Scene LoadScene(const std::string& spec, SceneFiles& files);
// LoadScene with the scene's animation (a still scene has frames 0).
AnimatedScene LoadAnimatedScene(const std::string& spec, SceneFiles& files);

// Folders of shipped scenes, searched in order: share/rowtrace/scenes beside an installed
// binary, then the source tree's scenes/ (a binary run from its build folder).
std::vector<std::string> ShippedSceneFolders();
// The path of the shipped scene `name` (teapot-3 -> .../scenes/spd/teapot-3.nff) that
// `files` can read, or empty.
std::string FindShippedScene(const std::string& name, const SceneFiles& files);
// Every shipped scene on disk, by name, with its path.
std::vector<std::pair<std::string, std::string>> ListShippedScenes();

// The loaders. Each reads `path` (and whatever it references) through `files`.
Scene LoadJsonScene(const std::string& path, SceneFiles& files);
Scene LoadNffScene(const std::string& path, SceneFiles& files);
Scene LoadObjScene(const std::string& path, SceneFiles& files);
// Tachyon's scene language (.dat): docs/scene-format.md, "Tachyon". A file of more than two
// `chunk_bytes` (0: 4 MiB) has its spheres and cylinders read ahead in chunks of about that
// size on every CPU; the scene is the same to the bit.
Scene LoadTachyonScene(const std::string& path, SceneFiles& files, size_t chunk_bytes = 0);

}  // namespace rowtrace
