// `rowtrace render` of an animated scene: the frames --frames picks, rendered one after
// another in one job (one MPI start-up, one scene broadcast), each written, or piped to
// the video encoder, by a thread of its own while the next renders.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "cli/render_command.h"
#include "scene/animation.h"
#include "scene/scene_files.h"

namespace rowtrace {

class Cluster;

// The frame numbers --frames picks from 1..frames: "all", "K" or "A-B". Throws UsageError.
std::vector<int> ParseFrames(const std::string& text, int frames);
// Whether `path` holds a printf conversion for the frame number (%d, %4d, %04d); "%%" is
// a percent sign. Throws UsageError for any other conversion, or more than one.
bool IsFramePattern(const std::string& path);
// IsFramePattern, false where it would throw: for a still image's file name.
bool NamesFrames(const std::string& path);
// The pattern with the frame number in it.
std::string FramePath(const std::string& pattern, int frame);
// The files a render names once, whatever its frames: the scene if it is a file, -o unless
// a pattern, --traced-map, --report, --profile unless a pattern, --checkpoint.
std::vector<std::pair<std::string, std::string>> SingleOutputFiles(const RenderOptions& o);
// Refuses (UsageError) two of `files`, each an option's name and its path, that are one
// file (SameFile): one would silently take the other's place. The first `known_distinct`
// are not compared among themselves again.
// Refuses an output that is one of the files the scene read (an include, a texture, an
// MTL library): writing it would destroy the scene. `outputs` as SingleOutputFiles gives.
void CheckOutputsSpareInputs(const std::vector<std::pair<std::string, std::string>>& outputs,
                             const SceneFiles& inputs);
void CheckDistinctFiles(const std::vector<std::pair<std::string, std::string>>& files,
                        size_t known_distinct = 0);
// .mp4 or .webm: encoded by the ffmpeg binary.
bool IsVideoPath(const std::string& path);
// The ffmpeg binary on PATH, or empty.
std::string FindFfmpeg();

struct SequencePlan {
  std::vector<int> frames;  // in order
  std::string output;       // a pattern, a video, a plain file (one frame), or empty
  bool video = false;
  bool pattern = false;
};

// Checks --frames and -o against each other and the animation; `default_output` when no
// -o was given. Throws UsageError.
SequencePlan PlanSequence(const RenderOptions& o, const Animation& animation, bool default_output);

// Everything a sequence renders from, on every rank.
struct SequenceJob {
  const Scene* base = nullptr;
  const Animation* animation = nullptr;
  ResolvedRender settings;  // with the base scene's size and defaults
  SequencePlan plan;        // the root's; other ranks receive its frames
  LoadTimes times;
  double t_start = 0;
};

// Root only, before any rendering: the frames still to render (all, or those the
// --checkpoint's frame log lacks under --resume), having refused existing outputs
// without --overwrite and a video without its encoder. Throws UsageError.
std::vector<int> FramesToRender(const RenderOptions& o, const SequenceJob& job);

// Collective: renders `todo` (the root's list; the others' is replaced by it). Returns the
// exit code.
int RunSequence(const RenderOptions& o, Cluster& cluster, const SequenceJob& job,
                std::vector<int> todo);

}  // namespace rowtrace
