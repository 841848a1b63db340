#include "scene/scene_files.h"

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "core/memory.h"

namespace rowtrace {

bool SceneFiles::Has(const std::string& path) const {
  if (files_.count(path)) return true;
  std::error_code ec;
  return disk_allowed_ && std::filesystem::is_regular_file(path, ec);
}

const std::string& SceneFiles::Read(const std::string& path, const std::string& referenced_from) {
  auto it = files_.find(path);
  if (it != files_.end()) return it->second;
  const std::string where = referenced_from.empty() ? path : referenced_from + ": " + path;
  if (!disk_allowed_) throw InputError(where + ": file was not sent with the scene");
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(path, ec);
  if (std::filesystem::is_directory(status)) throw InputError(where + ": is a folder, not a file");
  // Opening a pipe waits for a writer, and a device such as /dev/zero never ends.
  if (!ec && std::filesystem::exists(status) && !std::filesystem::is_regular_file(status))
    throw InputError(where + ": not a plain file (a pipe, device or socket)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(where + ": cannot open: " + std::strerror(errno));
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > (uint64_t{4} << 30)) throw InputError(where + ": file larger than 4 GiB");
  // Straight into one string of the file's size: a big mesh is read without regrowing.
  std::string bytes;
  if (!ec) {
    bytes.reserve(size);
    AdviseHugePages(bytes.data(), size);
    bytes.resize(size);
  }
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (in.bad() || static_cast<uint64_t>(in.gcount()) != bytes.size())
    throw InputError(where + ": read error");
  std::ostringstream rest;  // whatever the file grew by since its size was read
  rest << in.rdbuf();
  bytes += rest.str();
  return files_.emplace(path, std::move(bytes)).first->second;
}

}  // namespace rowtrace
