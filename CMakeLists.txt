cmake_minimum_required(VERSION 3.20)
project(rowtrace VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# Off by default: the binary runs on any x86-64 node, its vector kernels chosen at start-up
# (src/accel/isa.h). On, everything else is built for this machine's CPU too.
option(ROWTRACE_NATIVE "Build the code outside the ISA kernels for this CPU (-march=native)" OFF)
option(ROWTRACE_WERROR "Treat compiler warnings as errors (CI builds so)" OFF)
# Records every ray packet a render sends to the intersector, for bench/embree.sh's replay
# through Embree alone; off in builds that render, so that the hot path has no branch for it.
option(ROWTRACE_RAY_LOG "Build the renderer with ray recording (bench/embree.sh builds its own)" OFF)
option(ROWTRACE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

include(CheckCXXCompilerFlag)
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
if(ROWTRACE_NATIVE)
  check_cxx_compiler_flag(-march=native HAVE_MARCH_NATIVE)
  if(HAVE_MARCH_NATIVE)
    # Fused multiply-adds would round differently from the portable build.
    add_compile_options(-march=native -ffp-contract=off)
  endif()
endif()
# Nothing reads errno after a math call; without it sqrt is one instruction and lane loops
# vectorise.
add_compile_options(-Wall -Wextra -Wno-unused-parameter -fno-math-errno)
if(ROWTRACE_WERROR)
  add_compile_options(-Werror)
endif()
if(ROWTRACE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# DCHECKs (core/check.h) in the builds that hunt bugs; release renders pay nothing for them.
if(ROWTRACE_SANITIZE OR CMAKE_BUILD_TYPE STREQUAL "Debug")
  add_compile_definitions(ROWTRACE_DCHECKS)
endif()

find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
# The C API only: the MPI-2 C++ bindings (libmpi_cxx) would cost every start a library.
set(MPI_CXX_SKIP_MPICXX ON)
find_package(MPI REQUIRED COMPONENTS CXX)
# No run path: Debian's loader finds libmpi by its cache, while the path CMake would add
# for OpenMPI's development directory (and an empty entry, the working directory) sends
# every start through some 180 failed opens.
set(CMAKE_SKIP_BUILD_RPATH ON)
find_package(PNG REQUIRED)
find_package(ZLIB REQUIRED)
find_package(zstd REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(Threads REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)  # stb_image, for image textures

# One static library per folder of src/, each linking only the layers below it; the
# libraries that only one layer may use are PRIVATE to it. tests/layers.sh checks the
# includes against the same order.
function(rowtrace_layer name)
  cmake_parse_arguments(LAYER "" "" "PUBLIC;PRIVATE" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/${name}/*.cpp)
  list(FILTER sources EXCLUDE REGEX "_test\\.cpp$")
  list(FILTER sources EXCLUDE REGEX "/src/cli/main\\.cpp$")
  add_library(rowtrace_${name} STATIC ${sources})
  target_include_directories(rowtrace_${name} PUBLIC ${CMAKE_SOURCE_DIR}/src)
  target_link_libraries(rowtrace_${name} PUBLIC ${LAYER_PUBLIC} PRIVATE ${LAYER_PRIVATE})
endfunction()
rowtrace_layer(core PRIVATE ZLIB::ZLIB Threads::Threads)
target_compile_definitions(rowtrace_core PUBLIC ROWTRACE_VERSION="${PROJECT_VERSION}"
  ROWTRACE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
rowtrace_layer(scene PUBLIC rowtrace_core PRIVATE nlohmann_json::nlohmann_json tinyobjloader::tinyobjloader Threads::Threads PkgConfig::STB)
# Its numbers must round as tinyobjloader's (built without fused multiply-add) do.
set_source_files_properties(${CMAKE_SOURCE_DIR}/src/scene/obj_plain_parser.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
rowtrace_layer(accel PUBLIC rowtrace_scene PRIVATE embree TBB::tbb)

rowtrace_layer(render PUBLIC rowtrace_accel)
# The code built once per ISA: the flat intersector's kernels and the renderer's shading,
# for the x86-64 levels that match Embree's sse4.2, avx2 and avx512, each -march overriding
# -march=native. Without contraction into fused multiply-adds, which SSE4.2 lacks, every
# ISA gives the same bits.
foreach(level sse42:x86-64-v2:generic avx2:x86-64-v3:haswell avx512:x86-64-v4:icelake-server)
  string(REPLACE ":" ";" level ${level})
  list(GET level 0 isa)
  list(GET level 1 march)
  list(GET level 2 mtune)
  set_source_files_properties(${CMAKE_SOURCE_DIR}/src/accel/flat_kernels_${isa}.cpp
    ${CMAKE_SOURCE_DIR}/src/accel/embree_packets_${isa}.cpp
    ${CMAKE_SOURCE_DIR}/src/render/whitted_isa_${isa}.cpp
    PROPERTIES COMPILE_OPTIONS "-march=${march};-mtune=${mtune};-ffp-contract=off")
endforeach()
if(ROWTRACE_RAY_LOG)
  target_compile_definitions(rowtrace_render PUBLIC ROWTRACE_RAY_LOG)
endif()
rowtrace_layer(interp PUBLIC rowtrace_render)
rowtrace_layer(cluster PUBLIC rowtrace_interp PRIVATE MPI::MPI_CXX zstd::libzstd_shared Threads::Threads)
rowtrace_layer(image PUBLIC rowtrace_core PRIVATE PNG::PNG OpenEXR::OpenEXR ZLIB::ZLIB)
rowtrace_layer(sim PUBLIC rowtrace_cluster nlohmann_json::nlohmann_json)
rowtrace_layer(cli PUBLIC rowtrace_sim rowtrace_image PRIVATE CLI11::CLI11)

set_source_files_properties(src/cli/info.cpp PROPERTIES COMPILE_DEFINITIONS ROWTRACE_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
add_executable(rowtrace src/cli/main.cpp)
target_link_libraries(rowtrace PRIVATE rowtrace_cli)

# Installation: the binary, its scenes (found by name, `rowtrace render teapot-3`), the
# job scripts, the docs and a man page made from --help. `make deb` packages it.
include(GNUInstallDirs)
install(TARGETS rowtrace RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY scenes/ DESTINATION ${CMAKE_INSTALL_DATADIR}/rowtrace/scenes)
install(PROGRAMS scripts/jobs/slurm.sh scripts/jobs/pbs.sh scripts/jobs/hostfile.sh
        DESTINATION ${CMAKE_INSTALL_DATADIR}/rowtrace/jobs)
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
find_program(HELP2MAN help2man)
if(HELP2MAN)
  add_custom_command(OUTPUT rowtrace.1
    COMMAND sh -c "printf '[render options]\\n.nf\\n'; '$<TARGET_FILE:rowtrace>' render --help | sed 1,2d; printf '.fi\\n'" > render.h2m
    COMMAND ${HELP2MAN} --no-info --name "renders one image across the ranks of an MPI job"
            --include render.h2m --output rowtrace.1 $<TARGET_FILE:rowtrace>
    DEPENDS rowtrace VERBATIM)
  add_custom_target(manpage ALL DEPENDS rowtrace.1)
  install(FILES ${CMAKE_BINARY_DIR}/rowtrace.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
endif()
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME rowtrace)
set(CPACK_PACKAGE_CONTACT "rowtrace maintainers <rowtrace@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "ray tracer that renders one image across the ranks of an MPI job")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "openmpi-bin")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
include(CPack)

enable_testing()
find_package(GTest REQUIRED)
file(GLOB_RECURSE ROWTRACE_TESTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/*_test.cpp)
add_executable(rowtrace_tests ${ROWTRACE_TESTS})
target_link_libraries(rowtrace_tests PRIVATE rowtrace_cli PNG::PNG ZLIB::ZLIB PkgConfig::STB GTest::gtest GTest::gtest_main)
target_compile_definitions(rowtrace_tests PRIVATE
  ROWTRACE_BINARY="$<TARGET_FILE:rowtrace>")
add_dependencies(rowtrace_tests rowtrace)
include(GoogleTest)
gtest_discover_tests(rowtrace_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# Command-level tests (shell scripts driving the built binary, mpirun included).
file(GLOB ROWTRACE_SCRIPT_TESTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/*.sh)
foreach(script ${ROWTRACE_SCRIPT_TESTS})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME cli.${name} COMMAND bash ${script} $<TARGET_FILE:rowtrace> ${CMAKE_SOURCE_DIR})
  set_tests_properties(cli.${name} PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
endforeach()

find_package(benchmark QUIET)
if(benchmark_FOUND)
  file(GLOB ROWTRACE_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/*_bench.cpp)
  foreach(src ${ROWTRACE_BENCH_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    if(name STREQUAL "embree_replay_bench" AND NOT ROWTRACE_RAY_LOG)
      continue()
    endif()
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE rowtrace_cli ZLIB::ZLIB benchmark::benchmark)
  endforeach()
endif()

# The big meshes bench/load.sh loads, made when it runs rather than kept in the repository.
add_executable(displaced_sphere bench/displaced_sphere.cpp)

# libFuzzer harnesses for the loaders (clang only); `make fuzz` builds and runs them.
option(ROWTRACE_FUZZ "Build the libFuzzer harnesses in fuzz/ (needs clang)" OFF)
if(ROWTRACE_FUZZ)
  add_subdirectory(fuzz)
endif()
