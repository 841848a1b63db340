// The renderer's shading for one ISA (CMakeLists.txt gives this file its flags).
#define ROWTRACE_RENDER_ISA Isa::kAvx2
#include "render/renderer_isa_body.h"
