// Whitted shading for one ISA (CMakeLists.txt gives this file its flags).
#define ROWTRACE_RENDER_ISA Isa::kAvx2
#include "render/whitted_isa_body.h"
