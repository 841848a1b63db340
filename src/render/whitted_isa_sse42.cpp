// Whitted shading for one ISA (CMakeLists.txt gives this file its flags).
#define ROWTRACE_RENDER_ISA Isa::kSse42
#include "render/whitted_isa_body.h"
