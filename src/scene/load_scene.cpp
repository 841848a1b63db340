#include "scene/load_scene.h"

#include <algorithm>
#include <filesystem>

#include "core/error.h"
#include "scene/builtin_scenes.h"
#include "scene/json_loader.h"

namespace rowtrace {

namespace {

constexpr const char* kSceneSubfolders[] = {"", "spd/", "examples/"};
constexpr const char* kSceneExtensions[] = {".json", ".nff", ".obj", ".dat"};

std::string ExecutableFolder() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : exe.parent_path().string();
}

}  // namespace

std::vector<std::string> ShippedSceneFolders() {
  std::vector<std::string> folders;
  const std::string exe = ExecutableFolder();
  if (!exe.empty())
    folders.push_back(
        (std::filesystem::path(exe) / "../share/rowtrace/scenes").lexically_normal().string() +
        "/");
  folders.push_back(std::string(ROWTRACE_SOURCE_DIR) + "/scenes/");
  return folders;
}

std::string FindShippedScene(const std::string& name, const SceneFiles& files) {
  if (name.empty() || name.find('/') != std::string::npos || name.find('.') != std::string::npos)
    return "";
  for (const std::string& folder : ShippedSceneFolders())
    for (const char* sub : kSceneSubfolders)
      for (const char* ext : kSceneExtensions) {
        const std::string path = folder + sub + name + ext;
        if (files.Has(path)) return path;
      }
  return "";
}

std::vector<std::pair<std::string, std::string>> ListShippedScenes() {
  std::vector<std::pair<std::string, std::string>> found;
  const SceneFiles disk;
  for (const std::string& folder : ShippedSceneFolders()) {
    for (const char* sub : kSceneSubfolders) {
      std::error_code ec;
      std::vector<std::filesystem::path> entries;
      for (const auto& e : std::filesystem::directory_iterator(folder + sub, ec))
        entries.push_back(e.path());
      std::sort(entries.begin(), entries.end());
      for (const auto& path : entries) {
        const std::string name = path.stem().string();
        const bool known =
            std::any_of(found.begin(), found.end(), [&](const auto& f) { return f.first == name; });
        if (!known && FindShippedScene(name, disk) == path.string())
          found.emplace_back(name, path.string());
      }
    }
    if (!found.empty()) break;  // the installed scenes, or else the source tree's
  }
  return found;
}

Scene LoadScene(const std::string& given, SceneFiles& files) {
  return LoadAnimatedScene(given, files).base;
}

AnimatedScene LoadAnimatedScene(const std::string& given, SceneFiles& files) {
  AnimatedScene out;
  if (auto builtin = MakeBuiltinScene(given)) {
    builtin->Validate();
    out.base = std::move(*builtin);
    out.animation = BuiltinAnimation(given);
    return out;
  }
  std::string spec = given;
  if (!files.Has(spec))
    if (const std::string shipped = FindShippedScene(spec, files); !shipped.empty()) spec = shipped;
  std::string ext = std::filesystem::path(spec).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  Scene& scene = out.base;
  if (ext == ".json") {
    scene = LoadJsonScene(spec, files, nullptr, &out.animation);
  } else if (ext == ".nff") {
    scene = LoadNffScene(spec, files);
  } else if (ext == ".obj") {
    scene = LoadObjScene(spec, files);
  } else if (ext == ".dat") {
    scene = LoadTachyonScene(spec, files);
  } else {
    std::error_code ec;
    if (ext.empty() && !std::filesystem::exists(spec, ec))
      throw UsageError("unknown scene '" + spec +
                       "' (`rowtrace scenes` lists the built-in and shipped ones)");
    throw UsageError(spec + ": unknown scene format '" + ext + "' (known: .json .nff .obj .dat)");
  }
  scene.Validate();
  return out;
}

}  // namespace rowtrace
