// The renderer's shading for one ISA (CMakeLists.txt gives this file its flags).
#define ROWTRACE_RENDER_ISA Isa::kSse42
#include "render/renderer_isa_body.h"
