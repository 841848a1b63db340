#include "core/build_id.h"

#include <elf.h>
#include <link.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <vector>

#include "core/fnv1a.h"

namespace rowtrace {
namespace {

// The linker's GNU build ID of the executable (a hash of what it linked), read from its
// loaded notes: no bytes of the file need reading. Empty where it has none.
std::string GnuBuildId() {
  std::string id;
  dl_iterate_phdr(
      [](dl_phdr_info* info, size_t, void* out) {
        // The first object is the executable.
        for (int i = 0; i < info->dlpi_phnum; ++i) {
          const ElfW(Phdr)& ph = info->dlpi_phdr[i];
          if (ph.p_type != PT_NOTE) continue;
          const auto* at = reinterpret_cast<const char*>(info->dlpi_addr + ph.p_vaddr);
          const char* end = at + ph.p_memsz;
          while (at + sizeof(ElfW(Nhdr)) <= end) {
            ElfW(Nhdr) note;
            std::memcpy(&note, at, sizeof note);
            const char* name = at + sizeof note;
            const char* desc = name + ((note.n_namesz + 3) & ~3u);
            if (note.n_type == NT_GNU_BUILD_ID && note.n_namesz == 4 &&
                std::memcmp(name, "GNU", 4) == 0 && desc + note.n_descsz <= end) {
              auto* hex = static_cast<std::string*>(out);
              for (uint32_t k = 0; k < note.n_descsz; ++k) {
                char byte[3];
                std::snprintf(byte, sizeof byte, "%02x", static_cast<unsigned char>(desc[k]));
                *hex += byte;
              }
              return 1;
            }
            at = desc + ((note.n_descsz + 3) & ~3u);
          }
        }
        return 1;  // only the executable is looked at
      },
      &id);
  return id;
}

// The FNV-1a hash of the executable's bytes, where it carries no build ID.
std::string FileHash() {
  std::ifstream in("/proc/self/exe", std::ios::binary);
  if (!in) return "unknown";
  uint64_t h = kFnv1aStart;
  std::vector<char> block(1 << 16);
  while (in.read(block.data(), static_cast<std::streamsize>(block.size())) || in.gcount() > 0)
    h = Fnv1a(block.data(), static_cast<size_t>(in.gcount()), h);
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

}  // namespace

const std::string& BuildId() {
  static const std::string id = [] {
    const std::string gnu = GnuBuildId();
    return gnu.empty() ? FileHash() : gnu;
  }();
  return id;
}

}  // namespace rowtrace
