// The Embree packet writers for one ISA (CMakeLists.txt gives this file its flags).
#define ROWTRACE_EMBREE_PACKETS kEmbreePacketsSse42
#include "accel/embree_packets_body.h"
