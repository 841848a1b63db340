#include "cli/info.h"

#include <cstdio>
#include <string>
#include <thread>

#include "accel/accel.h"
#include "accel/isa.h"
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
  // Outside the ISA kernels the code is built for one ISA: baseline x86-64 unless
  // ROWTRACE_NATIVE tuned it for the build machine.
  std::printf("build     %s, %s code outside the ISA kernels%s\n", ROWTRACE_BUILD_TYPE,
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
  // tests/image_hashes.sh keys its hashes on this line: say nothing here that does not
  // change the images.
  std::printf("isa       %s (flat kernels and Embree)\n", IsaName(ActiveIsa()));
  std::printf(
      "cpu       runs %s; %s\n", RunnableIsas(DetectCpuFeatures()).c_str(),
      IsaForced() ? "ROWTRACE_ISA chose the isa" : "the best was chosen (ROWTRACE_ISA forces one)");
  std::printf("tbb       %s\n", ThreadPoolVersion().c_str());
  std::printf("mpi       %s\n", MpiLibraryVersion().c_str());
  std::printf("libpng    %s\n", PngLibraryVersion().c_str());
  std::printf("threads   %d (hardware), %d (TBB default)\n",
              static_cast<int>(std::thread::hardware_concurrency()), ThreadPoolDefaultThreads());
}

}  // namespace rowtrace
