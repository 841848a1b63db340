// The Embree packet writers for one ISA (CMakeLists.txt gives this file its flags).
#define ROWTRACE_EMBREE_PACKETS kEmbreePacketsAvx2
#include "accel/embree_packets_body.h"
