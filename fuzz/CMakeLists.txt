# libFuzzer harnesses for the scene loaders, the texture decoder and the scene message
# (ROWTRACE_FUZZ=ON, clang only); `make fuzz` builds and runs them. The code is compiled
# again here with the fuzzer's coverage instrumentation and the sanitizers, tinyobjloader
# and stb_image included.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "ROWTRACE_FUZZ needs clang: configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

file(GLOB ROWTRACE_FUZZ_LIB_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_SOURCE_DIR}/src/core/*.cpp ${CMAKE_SOURCE_DIR}/src/scene/*.cpp)
list(FILTER ROWTRACE_FUZZ_LIB_SOURCES EXCLUDE REGEX "_test\\.cpp$")
add_library(rowtrace_fuzz_lib STATIC ${ROWTRACE_FUZZ_LIB_SOURCES}
  ${CMAKE_CURRENT_SOURCE_DIR}/tinyobj_impl.cpp ${CMAKE_CURRENT_SOURCE_DIR}/stb_image_impl.cpp)
target_include_directories(rowtrace_fuzz_lib PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_compile_definitions(rowtrace_fuzz_lib PUBLIC ROWTRACE_VERSION="${PROJECT_VERSION}"
  ROWTRACE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_compile_options(rowtrace_fuzz_lib PUBLIC -g -fno-omit-frame-pointer
  -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined)
# zlib for core/png_segment.cpp; stb_image's header only, its code being stb_image_impl.cpp
target_include_directories(rowtrace_fuzz_lib PUBLIC ${STB_INCLUDE_DIRS})
# Without the null check on memcpy's arguments: stb_image 2.27 copies a PNG's empty first
# IDAT chunk to a buffer not yet allocated, 0 bytes to a null pointer, which does nothing.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/stb_image_impl.cpp PROPERTIES
  COMPILE_OPTIONS "-w;-fno-sanitize=nonnull-attribute")
target_link_libraries(rowtrace_fuzz_lib PUBLIC nlohmann_json::nlohmann_json ZLIB::ZLIB)

foreach(name nff obj json tachyon texture scene_wire)
  add_executable(fuzz_${name} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE rowtrace_fuzz_lib)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
# The scene message's hash check, which workers run on what they decode, lives with the
# cluster code but needs nothing of MPI.
target_sources(fuzz_scene_wire PRIVATE ${CMAKE_SOURCE_DIR}/src/cluster/scene_hash.cpp)
