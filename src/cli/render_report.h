// What a finished render tells: the JSON of --report, and the lines on stderr.
#pragma once

#include <string>

#include "accel/isa.h"
#include "cli/render_command.h"
#include "cluster/frame.h"
#include "interp/lost_objects.h"
#include "render/renderer.h"

namespace rowtrace {

// Wall-clock marks of the run (WallSeconds): started, scene loaded, frame rendered, files
// written.
struct RenderTimes {
  double start = 0, loaded = 0, rendered = 0, written = 0;
};

std::string RenderReportJson(const RenderOptions& o, const ResolvedRender& settings,
                             const FrameResult& frame, const Renderer& renderer,
                             const std::string& intersector, Isa isa, const LostObjects& lost,
                             const LoadTimes& times, const RenderTimes& t);

// One warning line on stderr when samples of `frame` had non-finite radiance (set to
// black), counted over every rank: where the first was, and how to render it again.
// `frame_number` is 0 for a still image.
void WarnNonFiniteSamples(const FrameResult& frame, const ResolvedRender& settings,
                          int frame_number);
// Unless --quiet: what was rendered, how fast, objects lost, where the image went.
void PrintRenderSummary(const RenderOptions& o, const ResolvedRender& settings,
                        const FrameResult& frame, const Renderer& renderer, const LostObjects& lost,
                        bool default_output, bool replaces_file);

}  // namespace rowtrace
