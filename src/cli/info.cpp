#include "cli/info.h"

#include <cstdio>
#include <string>
#include <thread>

#include "accel/accel.h"
#include "accel/parallel.h"
#include "cluster/mpi_info.h"
#include "image/image_io.h"

namespace rowtrace {

void PrintInfo() {
  std::printf("rowtrace  %s\n", ROWTRACE_VERSION);
  std::printf("compiler  %s\n",
#if defined(__clang__)
              ("clang " + std::string(__clang_version__)).c_str()
#elif defined(__GNUC__)
              ("gcc " + std::string(__VERSION__)).c_str()
#else
              "unknown"
#endif
  );
  std::printf("build     %s, %s vector code%s\n", ROWTRACE_BUILD_TYPE,
#if defined(__AVX512F__)
              "AVX-512",
#elif defined(__AVX2__)
              "AVX2",
#elif defined(__SSE4_2__)
              "SSE4.2",
#else
              "SSE2",
#endif
#if defined(__SANITIZE_ADDRESS__)
              ", sanitizers"
#else
              ""
#endif
  );
  std::printf("embree    %s\n", Accel::EmbreeVersion().c_str());
  std::printf("isa       %s (best this CPU offers Embree)\n", Accel::EmbreeIsa().c_str());
  std::printf("tbb       %s\n", ThreadPoolVersion().c_str());
  std::printf("mpi       %s\n", MpiLibraryVersion().c_str());
  std::printf("libpng    %s\n", PngLibraryVersion().c_str());
  std::printf("threads   %d (hardware), %d (TBB default)\n",
              static_cast<int>(std::thread::hardware_concurrency()), ThreadPoolDefaultThreads());
}

}  // namespace rowtrace
