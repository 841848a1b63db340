// tinyobjloader compiled into the fuzzers, so that its code is instrumented too (the
// library build links Debian's shared library instead).
#define TINYOBJLOADER_IMPLEMENTATION
#include <tiny_obj_loader.h>
