// What a render's own buffers take on a rank before it starts (the frame's pixels in the
// forms kept, the traced-pixel map, a journal read back), held against what the machine, its
// cgroup and its address-space limit leave: a render that cannot fit is refused in seconds
// with both figures, not killed by the kernel hours later.
#pragma once

#include <string>

#include "cli/render_command.h"

namespace rowtrace {

struct BufferNeed {
  double bytes = 0;
  std::string parts;  // "float rows 12.9 GB, traced-pixel map 12.9 GB"
};

// The buffers of one rank: the root gathers the frame (`frames_held` of them at once for a
// sequence); a worker holds only bands in flight.
BufferNeed RenderBuffers(const RenderOptions& o, const ResolvedRender& r, bool root,
                         bool distributed, int frames_held);

// Throws RuntimeFailure (exit 1) when `need` exceeds what AvailableMemory leaves.
void CheckBuffersFit(const BufferNeed& need);

}  // namespace rowtrace
