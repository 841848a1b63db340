// The bytes of every file a scene is made of. Loaders read through it, so that rank 0 can
// send a scene's files to ranks on hosts that have no copy of them.
#pragma once

#include <map>
#include <string>

namespace rowtrace {

class SceneFiles {
 public:
  // Reads from disk and remembers each file; or, when built from a file map, only
  // serves what the map holds.
  SceneFiles() = default;
  explicit SceneFiles(std::map<std::string, std::string> files)
      : files_(std::move(files)), disk_allowed_(false) {}

  // The file's bytes; throws InputError naming `path` (and `referenced_from`, when given)
  // if it cannot be read. Files over 4 GiB, and what is not a plain file, are refused.
  const std::string& Read(const std::string& path, const std::string& referenced_from = "");

  const std::map<std::string, std::string>& files() const { return files_; }
  // Whether Read(path) would find the file: in the map, or on disk when disk is allowed.
  bool Has(const std::string& path) const;

  // Whether the loaders reading through this refuse what they could recover from
  // (`--strict`).
  bool strict() const { return strict_; }
  void set_strict(bool strict) { strict_ = strict; }

 private:
  std::map<std::string, std::string> files_;
  bool disk_allowed_ = true;
  bool strict_ = false;
};

}  // namespace rowtrace
