// The two roles of an MPI frame, after the set-up in frame_mpi.cpp: the root hands out
// work and gathers, journals and reports the rows; a worker renders what it is given.
#pragma once

#include <vector>

#include "cluster/cluster.h"
#include "cluster/frame.h"
#include "cluster/journal.h"
#include "cluster/mpi_link.h"
#include "cluster/render_lanes.h"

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

// What the frame's and the sequence's roles share.
// The root ends the job with the line a worker's kTagFailed message `bytes` carries.
[[noreturn]] void AbortWithWorkerFailure(Cluster& cluster, int src, const std::string& bytes);
// The root ends the job when a worker not yet `done` has been silent for over `timeout`
// seconds (Incoming::Silent).
void AbortOnSilentRanks(Cluster& cluster, const std::vector<bool>& done, const Incoming& incoming,
                        double timeout);
// A worker whose lanes failed tells the root, which prints the line and ends the job; if
// the root cannot, the worker ends it after 10 s. `failure` keeps the first failure.
void StopOnLaneFailure(Cluster& cluster, RenderLanes& lanes, std::string* failure, int* code);
// A worker's last message, its RankReport of `rows` sent, then the job's final barrier.
void SendFinalReport(const RenderLanes& lanes, const Outgoing& out, int64_t rows);

}  // namespace rowtrace
