// The flat kernels for one ISA (CMakeLists.txt gives this file its flags).
#define ROWTRACE_FLAT_KERNELS kFlatKernelsAvx2
#include "accel/flat_kernels_body.h"
