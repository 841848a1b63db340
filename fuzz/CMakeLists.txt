# libFuzzer harnesses for the scene loaders (ROWTRACE_FUZZ=ON, clang only); `make fuzz`
# builds and runs them. The loaders are compiled again here with the fuzzer's coverage
# instrumentation and the sanitizers, tinyobjloader included.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "ROWTRACE_FUZZ needs clang: configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

file(GLOB ROWTRACE_FUZZ_LIB_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_SOURCE_DIR}/src/core/*.cpp ${CMAKE_SOURCE_DIR}/src/scene/*.cpp)
list(FILTER ROWTRACE_FUZZ_LIB_SOURCES EXCLUDE REGEX "_test\\.cpp$")
add_library(rowtrace_fuzz_lib STATIC ${ROWTRACE_FUZZ_LIB_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/tinyobj_impl.cpp)
target_include_directories(rowtrace_fuzz_lib PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_compile_definitions(rowtrace_fuzz_lib PUBLIC ROWTRACE_VERSION="${PROJECT_VERSION}"
  ROWTRACE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_compile_options(rowtrace_fuzz_lib PUBLIC -g -fno-omit-frame-pointer
  -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined)
# zlib for core/png_segment.cpp, stb_image for scene/texture.cpp
target_link_libraries(rowtrace_fuzz_lib PUBLIC nlohmann_json::nlohmann_json ZLIB::ZLIB PkgConfig::STB)

foreach(name nff obj json)
  add_executable(fuzz_${name} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE rowtrace_fuzz_lib)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
