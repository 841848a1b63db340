#include "cli/render_memory.h"

#include <algorithm>

#include "cli/render_sequence.h"
#include "core/error.h"
#include "core/memory.h"
#include "image/image_io.h"
#include "interp/interpolator.h"

namespace rowtrace {
namespace {

// A PNG segment's bytes a pixel, at the least: the SPD scenes and whitted deflate to 0.2 to
// 0.9 (docs/cluster.md). The need is a floor, so a borderline render is not refused.
constexpr double kPngBytesPerPixel = 0.2;

void Add(BufferNeed* need, const char* part, double bytes) {
  if (bytes <= 0) return;
  need->bytes += bytes;
  need->parts += (need->parts.empty() ? "" : ", ") + std::string(part) + " " + FormatBytes(bytes);
}

}  // namespace

BufferNeed RenderBuffers(const RenderOptions& o, const ResolvedRender& r, bool root,
                         bool distributed, int frames_held) {
  BufferNeed need;
  const double pixels = static_cast<double>(r.render.width) * r.render.height;
  const RunOptions& run = r.run;
  if (!root) {
    // A band of rows a thread, with its origins and its encoding for the wire.
    const double rows = r.interp.mode == InterpMode::kBlock ? r.interp.step : 1;
    Add(&need, "bands in flight", rows * r.render.width * 26.0 * std::max(1, run.threads));
    return need;
  }
  uint8_t forms = run.keep_form | (run.checkpoint.empty() ? 0 : kBandLinear);
  if (distributed) forms |= DeliveredForm(run.wire);
  const double frames = std::max(1, frames_held);
  if (forms & kBandLinear) Add(&need, "float rows", frames * pixels * sizeof(RGB));
  if (forms & kBandDisplay) Add(&need, "8-bit rows", frames * pixels * 3);
  // A PNG file is made of segments, gathered or encoded at the end.
  const bool png = !o.output.empty() && !IsVideoPath(o.output) &&
                   FormatFromPath(NamesFrames(o.output) ? FramePath(o.output, 1) : o.output) ==
                       ImageFormat::kPng;
  if ((forms & kBandPng) || png) Add(&need, "PNG segments", frames * pixels * kPngBytesPerPixel);
  if (run.TracksOrigins()) Add(&need, "pixel origins", pixels);
  if (!o.traced_map.empty())
    Add(&need, "traced-pixel map", pixels * (sizeof(RGB) + kPngBytesPerPixel));
  // Resumed, the journal is read whole and parsed into rows: 13 bytes a pixel, twice.
  if (o.resume) Add(&need, "the journal read back", 2.0 * pixels * (sizeof(RGB) + 1));
  return need;
}

void CheckBuffersFit(const BufferNeed& need) {
  const MemoryRoom room = AvailableMemory();
  if (room.bytes == UINT64_MAX || need.bytes <= static_cast<double>(room.bytes)) return;
  throw RuntimeFailure("out of memory: this render needs at least " + FormatBytes(need.bytes) +
                       " for its buffers (" + need.parts + "), and " + room.limit + " leaves " +
                       FormatBytes(static_cast<double>(room.bytes)));
}

}  // namespace rowtrace
