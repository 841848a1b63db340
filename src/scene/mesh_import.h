// Loading NFF and OBJ files as parts of a larger scene: a JSON scene places them with a
// transform next to its own camera and lights.
#pragma once

#include <string>
#include <vector>

#include "core/transform.h"
#include "scene/load_scene.h"
#include "scene/scene.h"
#include "scene/scene_files.h"

namespace rowtrace {

// Where loaders send warnings: appended to `*warnings` when given, else printed to stderr
// as "warning: ..." lines.
struct ImportOptions {
  std::vector<std::string>* warnings = nullptr;
  // Problems a reader can recover from (docs/scene-format.md) are errors, not warnings;
  // also when `files.strict()` says so.
  bool strict = false;
};

// A whole NFF scene: camera, background, lights, materials and geometry. Throws InputError
// with file:line for bad input. LoadNffScene(path, files) is this with default options.
Scene ImportNff(const std::string& path, SceneFiles& files, const ImportOptions& options = {});

// Materials and geometry of an OBJ file (its MTL libraries read through `files` too), with
// no lights and the default camera: nothing is framed and no warning about that is given.
// LoadObjScene adds a camera framing the bounds and a light, and warns that it did so.
Scene ImportObj(const std::string& path, SceneFiles& files, const ImportOptions& options = {});

// ImportNff or ImportObj by the extension of `path` (case-insensitive .nff or .obj);
// throws InputError naming `path` for any other extension.
Scene ImportMeshFile(const std::string& path, SceneFiles& files, const ImportOptions& options = {});

// Appends `from`'s materials and geometry to `into`, transformed by `t`: material ids are
// renumbered, mesh names kept, triangle winding flipped where `t` mirrors (so the front
// side stays the front), normals transformed by the inverse transpose. Sphere and cone
// radii scale with a uniform scale; a transform that would make a sphere or cone
// elliptical (non-uniform scale, shear) is an InputError, as is a non-affine, non-finite or
// singular `t`. `from`'s camera, lights, background and ambient are not used.
void AppendScene(Scene& into, const Scene& from, const Transform& t);

// Appends `from`'s lights to `into`, their positions transformed by `t`.
void AppendLights(Scene& into, const Scene& from, const Transform& t);

}  // namespace rowtrace
