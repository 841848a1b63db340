// The two roles of an MPI frame, after the set-up in frame_mpi.cpp: the root hands out
// work and gathers, journals and reports the rows; a worker renders what it is given.
#pragma once

#include <vector>

#include "cluster/cluster.h"
#include "cluster/frame.h"
#include "cluster/journal.h"
#include "cluster/mpi_link.h"

namespace rowtrace {

// `todo` lists the bands still to render, the same on every rank; `info` every rank's
// RankInfo; `t0` the MPI_Wtime at which the render starts.
void RunRoot(const Interpolator& bands, const RunOptions& options, Cluster& cluster,
             const std::vector<RankInfo>& info, const std::vector<int>& todo, Journal* journal,
             double t0, FrameResult* result);
void RunWorker(const Interpolator& bands, const RunOptions& options, Cluster& cluster, int threads,
               const std::vector<int>& todo, FrameResult* result);

// The same for a sequence (RenderSequence): `options` are the job's, `startup` the seconds
// before its render began (the first frame's set-up).
void RunSequenceRoot(int count, const FrameProvider& frame_at, const FrameSink& sink,
                     const RunOptions& options, Cluster& cluster, const std::vector<RankInfo>& info,
                     double startup);
void RunSequenceWorker(const FrameProvider& frame_at, const RunOptions& options, Cluster& cluster,
                       int threads);

}  // namespace rowtrace
