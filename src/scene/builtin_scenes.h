// Scenes compiled into rowtrace, selected by name on the command line.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "scene/animation.h"
#include "scene/scene.h"

namespace rowtrace {

struct BuiltinSceneInfo {
  std::string name;
  std::string summary;  // one line for `rowtrace scenes`
};

const std::vector<BuiltinSceneInfo>& BuiltinScenes();

// `spec` is a name, optionally with a parameter after a colon ("sphereflake:3" for depth
// 3). Returns nothing when no built-in has that name; throws UsageError for a bad parameter.
std::optional<Scene> MakeBuiltinScene(const std::string& spec);

// The animation of a built-in scene (frames 0 for a still one).
Animation BuiltinAnimation(const std::string& spec);

constexpr int kOrbitFrames = 240;
Scene MakeWhittedScene();
Scene MakeOrbitScene();  // frame 1 of MakeOrbitAnimation
Animation MakeOrbitAnimation();
Scene MakeSphereflakeScene(int depth);
Scene MakeImbalanceScene();
Scene MakeThinScene();

}  // namespace rowtrace
